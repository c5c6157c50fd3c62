"""Damper tuning: the slowest mode's decay rate against the damper coefficient, and its optimum.

For a coefficient c the decay rate of the slowest mode is
    sigma(c) = min over the eigenvalues of the damped linear model (core.gyrostat.model) of -Re lambda  (1/s)
and the settling time (to 1 % of the amplitude) is ln(100) / sigma. Too little damping leaves the
librations ringing, too much locks the damper to the body (the sphere turns with it; a stiff rate
damper pins the relative rate and the librations become slow creeping modes), so sigma has an
interior maximum: the optimum damper.

Rate damper: D = k diag(r) / max(r) for the given relative coefficients r; the coefficient of the
curve is k = max(D) (N m s), one common scale. Spherical damper: the coupling c (N m s) for a
given sphere inertia Jd.

The optimum: the best point of a log-spaced grid, refined by a bounded scalar search on log c
between its grid neighbours (sigma is continuous but has a kink where two modes' decay rates
cross, which is where the optimum usually sits; the bounded search does not need derivatives).
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from core._types import FloatArray, Vector
from core._validate import finite_array, finite_float, positive_float
from core.body.inertia import principal_moments
from core.errors import OrbitNotPhysicalError
from core.gyrostat.linear import stiff_split
from core.gyrostat.model import (
    DAMPER_COEFFICIENT_RANGE,
    EIGEN_TOL,
    SETTLING_FACTOR,
    DamperError,
    RateDamper,
    SphericalDamper,
    check_pitch_wheel,
    gyrostat_state_matrix,
)

DEFAULT_DECADES = 3.0
"""Without a range the curve spans c0 10^-3 .. c0 10^3 around the natural scale c0 (N m s):
n max(I) for the rate damper, n Jd for the sphere (a damper torque of the order of the
gyroscopic and GG torques at rates of order n)."""
DEFAULT_POINTS = 121
MIN_POINTS, MAX_POINTS = 11, 2001
XTOL_LOG10 = 1e-6
"""Refinement stops when log10(c) is known to 1e-6 (c to 2.3 ppm)."""


@dataclass(frozen=True)
class DamperDesign:
    """What to tune: the damper's kind and the parts that stay fixed.

    kind : 'rate' or 'spherical'
    relative_coefficients : (3,) or None  rate damper: r >= 0, not all zero (dimensionless).
    inertia_kg_m2 : float or None  spherical damper: Jd (kg m^2).
    """

    kind: str
    relative_coefficients: tuple[float, ...] | None = None
    inertia_kg_m2: float | None = None

    def damper(self, coefficient_n_m_s: float) -> RateDamper | SphericalDamper:
        """The damper with coefficient c (N m s)."""
        if self.kind == "rate":
            r = np.asarray(self.relative_coefficients)
            return RateDamper(tuple(float(v) for v in coefficient_n_m_s * r / r.max()))
        return SphericalDamper(self.sphere_inertia_kg_m2(), float(coefficient_n_m_s))

    def sphere_inertia_kg_m2(self) -> float:
        """Jd (kg m^2) of a spherical design."""
        if self.inertia_kg_m2 is None:
            raise DamperError(f"a spherical damper design needs inertia_kg_m2 (kg m^2), found None ({self.kind})")
        return float(self.inertia_kg_m2)


def rate_damper_design(relative_coefficients: Vector) -> DamperDesign:
    r = finite_array(relative_coefficients, "damper relative_coefficients (dimensionless)", shape=(3,),
                     error=DamperError)
    if np.any(r < 0.0) or not np.any(r > 0.0):
        raise DamperError(f"damper relative_coefficients must be >= 0 and not all zero, found {r.tolist()}")
    return DamperDesign("rate", relative_coefficients=tuple(float(v) for v in r))


def spherical_damper_design(inertia_kg_m2: float) -> DamperDesign:
    return DamperDesign("spherical", inertia_kg_m2=positive_float(inertia_kg_m2, "damper inertia_kg_m2 (kg m^2)",
                                                                    DamperError))


@dataclass(frozen=True)
class DamperOptimum:
    """coefficient_n_m_s (N m s), slowest_decay_rate_1_s (1/s), settling_time_s (s),
    at_range_edge : bool  the best grid point is an end of the range (widen it)."""

    coefficient_n_m_s: float
    slowest_decay_rate_1_s: float
    settling_time_s: float
    at_range_edge: bool


@dataclass(frozen=True)
class DamperCurve:
    """The tuning curve and its optimum.

    coefficient_n_m_s : (N,) log-spaced coefficients (N m s).
    slowest_decay_rate_1_s : (N,) sigma at each (1/s); <= 0 where some mode does not decay.
    settling_time_s : (N,) ln(100) / sigma, NaN where sigma <= 0.
    optimum : DamperOptimum or None  None when no coefficient in the range makes every mode decay
        (sigma <= EIGEN_TOL n throughout: an undamped axis, or a design unstable without damping).
    reason : str or None  Why there is no optimum.
    design : DamperDesign; range_chosen : bool (True when the default range was used).
    """

    coefficient_n_m_s: FloatArray
    slowest_decay_rate_1_s: FloatArray
    settling_time_s: FloatArray
    optimum: DamperOptimum | None
    reason: str | None
    design: DamperDesign
    range_chosen: bool


def slowest_decay_rate(moments: Vector, n_rad_s: float, wheel_momentum_n_m_s: Vector | None,
                       damper: RateDamper | SphericalDamper | None) -> float:
    """min over the eigenvalues of -Re lambda (1/s) of the damped linear model.

    A stiff damper's eigenvalues come from core.gyrostat.stiff's split (its slow modes decay as 1 / c, below
    eig's rounding of the whole matrix); otherwise numpy's eigvals of the state matrix.
    """
    a = gyrostat_state_matrix(moments, n_rad_s, wheel_momentum_n_m_s, damper)
    m = np.asarray(moments, dtype=float)
    split = stiff_split(a, m, n_rad_s, check_pitch_wheel(wheel_momentum_n_m_s, m, n_rad_s), damper)
    if split is None:
        return float(np.min(-np.linalg.eigvals(a).real))
    return min(-pr.eigenvalue.real for pr in split.pairs)


def split_answers(moments: Vector, n_rad_s: float, wheel_momentum_n_m_s: Vector | None,
                  damper: RateDamper | SphericalDamper) -> bool:
    """Whether the damper is stiff, so that core.gyrostat.stiff's split gives the decay rates (signs exact)."""
    m = np.asarray(moments, dtype=float)
    a = gyrostat_state_matrix(m, n_rad_s, wheel_momentum_n_m_s, damper)
    return stiff_split(a, m, n_rad_s, check_pitch_wheel(wheel_momentum_n_m_s, m, n_rad_s), damper) is not None


def default_range(moments: Vector, n_rad_s: float, design: DamperDesign) -> tuple[float, float]:
    """(lo, hi) N m s, DEFAULT_DECADES either side of the natural scale (see DEFAULT_DECADES), within the
    coefficients the body accepts (core.gyrostat.inputs.DAMPER_COEFFICIENT_RANGE times n min(I))."""
    c0 = n_rad_s * (float(np.max(moments)) if design.kind == "rate" else design.sphere_inertia_kg_m2())
    f = 10.0**DEFAULT_DECADES
    scale = float(n_rad_s) * float(np.min(moments))
    return max(c0 / f, DAMPER_COEFFICIENT_RANGE[0] * scale), min(c0 * f, DAMPER_COEFFICIENT_RANGE[1] * scale)


def check_range(coefficient_range_n_m_s: Vector) -> tuple[float, float]:
    lo, hi = (finite_float(v, "coefficient_range_n_m_s (N m s)", DamperError) for v in coefficient_range_n_m_s)
    if not 0.0 < lo < hi:
        raise DamperError(f"coefficient_range_n_m_s must be [lo, hi] with 0 < lo < hi (N m s), found [{lo:g}, {hi:g}]")
    return lo, hi


def tune_damper(moments: Vector, n_rad_s: float, design: DamperDesign, wheel_momentum_n_m_s: Vector | None = None,
                coefficient_range_n_m_s: Vector | None = None, points: int = DEFAULT_POINTS) -> DamperCurve:
    """The tuning curve over a range (given or DEFAULT_DECADES around the natural scale) and its optimum.

    Parameters
    ----------
    moments : (3,)  Principal moments of the body without the sphere (kg m^2).
    n_rad_s : float  Mean motion (rad/s).
    design : DamperDesign  (rate_damper_design or spherical_damper_design).
    wheel_momentum_n_m_s : (3,) or None  A pitch wheel [0, 0, hz] (N m s).
    coefficient_range_n_m_s : (lo, hi) or None  (N m s).
    points : int  Grid points, log-spaced.

    Returns
    -------
    DamperCurve
    """
    m = principal_moments(moments)
    n = positive_float(n_rad_s, "n_rad_s", OrbitNotPhysicalError)
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or not MIN_POINTS <= points <= MAX_POINTS:
        raise DamperError(f"points must be an integer in [{MIN_POINTS}, {MAX_POINTS}], found {points!r}")
    chosen = coefficient_range_n_m_s is None
    if coefficient_range_n_m_s is None:
        lo, hi = default_range(m, n, design)
    else:
        lo, hi = check_range(coefficient_range_n_m_s)
    gyrostat_state_matrix(m, n, wheel_momentum_n_m_s, design.damper(lo))  # validates the wheel once

    def sigma(c):
        return slowest_decay_rate(m, n, wheel_momentum_n_m_s, design.damper(c))

    cs = np.logspace(math.log10(lo), math.log10(hi), int(points))
    sig = np.array([sigma(c) for c in cs])
    k = int(np.argmax(sig))
    edge = k in (0, len(cs) - 1)
    c_best, s_best = float(cs[k]), float(sig[k])
    if not edge:
        res = minimize_scalar(lambda u: -sigma(10.0**u), bounds=(math.log10(cs[k - 1]), math.log10(cs[k + 1])),
                              method="bounded", options={"xatol": XTOL_LOG10})
        if -res.fun > s_best:
            c_best, s_best = float(10.0**res.x), float(-res.fun)
    with np.errstate(divide="ignore"):
        settle = np.where(sig > 0.0, SETTLING_FACTOR / np.where(sig > 0.0, sig, 1.0), np.nan)
    # eig's roots within EIGEN_TOL n of the axis are on it; a stiff damper's split gives real parts of known sign
    floor = 0.0 if split_answers(m, n, wheel_momentum_n_m_s, design.damper(c_best)) else EIGEN_TOL * n
    if s_best <= floor:
        reason = (f"no coefficient in [{lo:.6g}, {hi:.6g}] N m s makes every mode decay: the slowest decay rate is at "
                  f"most {s_best:.3g} 1/s (expected > {floor:.3g} 1/s); a mode is left undamped (a zero "
                  "relative coefficient) or the design is unstable without the damper")
        return DamperCurve(cs, sig, settle, None, reason, design, chosen)
    optimum = DamperOptimum(c_best, s_best, SETTLING_FACTOR / s_best, edge)
    return DamperCurve(cs, sig, settle, optimum, None, design, chosen)
