"""/v1/sweeps schemas, by subject: the request and its plan (sweeps_request), the job and its
summary (sweeps_result). Re-exported here, so ``from app.schemas.sweeps import ...`` keeps working."""

from .sweeps_request import (
    DEG,
    MAX_GRID_VALUES,
    MAX_VALUE,
    SWEEP_EXAMPLES,
    DistributionIn,
    SweepDistributions,
    SweepPlan,
    SweepRequest,
    max_steps_per_run,
)
from .sweeps_result import (
    GridPointOutcomes,
    GridPointSummary,
    Percentiles,
    ProgressOut,
    Proportion,
    RunError,
    RunMetrics,
    State,
    SweepJob,
    SweepList,
    SweepOutcomes,
    SweepPercentiles,
    SweepSummary,
    WorstRun,
)

__all__ = [
    "DEG", "MAX_GRID_VALUES", "MAX_VALUE", "SWEEP_EXAMPLES", "DistributionIn", "GridPointOutcomes", "GridPointSummary",
    "Percentiles", "ProgressOut", "Proportion", "RunError", "RunMetrics", "State", "SweepDistributions", "SweepJob",
    "SweepList", "SweepOutcomes", "SweepPercentiles", "SweepPlan", "SweepRequest", "SweepSummary", "WorstRun",
    "max_steps_per_run",
]
