"""Statistics of sweep outcomes: proportions with confidence intervals, percentiles."""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.stats import beta


@dataclass(frozen=True)
class Proportion:
    """Estimated probability of an outcome with a two-sided Clopper-Pearson interval."""

    successes: int
    trials: int
    estimate: float
    lower: float
    upper: float
    confidence: float


def clopper_pearson(successes: int, trials: int, confidence: float = 0.95) -> Proportion:
    """Exact (Clopper-Pearson) binomial confidence interval for successes out of trials.

    lower = Beta(a/2; k, n - k + 1), upper = Beta(1 - a/2; k + 1, n - k), a = 1 - confidence,
    with lower = 0 at k = 0 and upper = 1 at k = n. It never undercovers.
    """
    k, n = int(successes), int(trials)
    if n <= 0:
        return Proportion(k, n, float("nan"), 0.0, 1.0, confidence)
    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return Proportion(k, n, k / n, lo, hi, confidence)


PERCENTILES = (1, 5, 25, 50, 75, 95, 99)


def percentiles(values: npt.ArrayLike, qs: Sequence[float] = PERCENTILES) -> dict[str, float | None]:
    """Percentiles of the finite values (NaN rows, e.g. non-physical runs, are left out)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {f"p{q}": None for q in qs}
    return {f"p{q}": float(x) for q, x in zip(qs, np.percentile(v, qs), strict=True)}
