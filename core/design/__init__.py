"""Design optimisation: the design problem and its evaluation (problem), the pointing objective (pointing), the
rods' settling time by simulation (magnetic),
domination and hypervolume (pareto). The optimiser that drives them lives in the app (a job on the sweep
backends); these are plain functions of floats and arrays."""

from core.design.magnetic import SettlingSpec, design_magnetics, settling_time
from core.design.pareto import dominates, hypervolume, non_dominated
from core.design.pointing import (
    INDICES,
    PointingIndexError,
    PointingSpec,
    check_pointing,
    design_pointing,
    pointing_error,
)
from core.design.problem import (
    COL,
    EVALUATION_COLUMNS,
    MAXIMISED,
    QUANTITIES,
    VARIABLES,
    Constraint,
    DesignProblem,
    Evaluation,
    design_parts,
    evaluate,
    evaluate_rows,
    stability_margins,
)

__all__ = [
    "COL", "EVALUATION_COLUMNS", "INDICES", "MAXIMISED", "QUANTITIES", "VARIABLES", "Constraint", "DesignProblem",
    "Evaluation", "PointingIndexError", "PointingSpec", "SettlingSpec", "check_pointing", "design_magnetics",
    "design_parts", "design_pointing", "dominates", "evaluate", "evaluate_rows", "hypervolume", "non_dominated",
    "pointing_error", "settling_time", "stability_margins",
]
