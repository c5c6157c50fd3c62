"""One design's linear stability, decided once: the verdicts, their source, the conditions, the modes, the damping.

:func:`analyse_design` answers POST /v1/stability and the verdict and damping fields of POST /v1/linear-model: the
routers only format its :class:`DesignAnalysis`. Two paths:

* the rigid body (no wheel, no damper), either linear model: the verdicts and the region of the diagram from
  core.stability.classification.classify, the analytic roots (core.linear.rigid_body), and the modes' decay from
  those roots without eig (core.gyrostat.linear.rigid_damped_modes);
* with a pitch wheel or a damper (gravity gradient only): core.gyrostat.linear.gyrostat_linear_model. The per-mode
  verdicts come from the undamped gyrostat's conditions (no damper, docs/physics.md#gyrostat-stability), from a
  stiff damper's split (real parts of established sign), or else from each block's eigenvalues; with hz != 0 the
  conditions are the gyrostat's and the diagram's region does not apply.

An eigenvalue within EIGEN_TOL n of the imaginary axis is on it (core.gyrostat.linear): the design is
asymptotically stable when its slowest decay rate exceeds that, and then settles (to 1 %) in ln(100) / that rate.
"""

from collections.abc import Sequence
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from core._records import frozen_dataclass
from core.body.inertia import k_parameters
from core.gyrostat.conditions import CONDITION_EXPRESSIONS, gyrostat_conditions, gyrostat_mode_codes
from core.gyrostat.linear import (
    EIGEN_TOL,
    SETTLING_FACTOR,
    GyrostatLinearModel,
    block_states,
    gyrostat_linear_model,
    rigid_damped_modes,
    verdict_from_eigenvalues,
)
from core.linear.rigid_body import Roots, analytic_eigenvalue_list, natural_modes, principal_roots
from core.stability.classification import BOUNDARY_TOL, VERDICTS, Condition, StabilityResult, classify

GYROSTAT_CONDITION_NOTE = ", A = Kx + hz / (n Ix), B = Ky + hz / (n Iy)"
"""Appended to each condition's expression with a pitch wheel: the gyrostat's conditions are the rigid body's in A
and B (docs/physics.md#gyrostat-stability)."""


@frozen_dataclass
class Damping:
    """How the modes decay: the fields every design answer carries, rigid or not.

    damped_modes : list of core.gyrostat.linear.DampedMode  Slowest decay first.
    asymptotically_stable : bool  slowest_decay_rate_1_s > EIGEN_TOL n (with a stiff damper: > 0, sign known).
    slowest_decay_rate_1_s : float  min of -Re lambda (1/s).
    settling_time_s : float or None  ln(100) / slowest decay rate, when asymptotically stable (s).
    wheel_momentum_n_m_s : (3,) list of float  The wheel used (N m s); zeros for the rigid body.
    wheel_parameter : float  hz / (n Iz) (dimensionless).
    damper : core.gyrostat RateDamper, SphericalDamper or None.
    conditioning : core.gyrostat.linear.EigenConditioning or None  Set with a stiff damper.
    """

    damped_modes: list
    asymptotically_stable: bool
    slowest_decay_rate_1_s: float
    settling_time_s: float | None
    wheel_momentum_n_m_s: list
    wheel_parameter: float
    damper: object
    conditioning: object


@frozen_dataclass
class DesignAnalysis:
    """One design's linear stability (see the module docstring).

    model : 'gravity_gradient' | 'torque_free'
    k : (Kx, Ky, Kz)  (dimensionless).
    classification : core.stability.classification.StabilityResult  The diagram's verdicts, region, conditions.
    verdict, pitch, roll_yaw : 'stable' | 'neutral' | 'unstable'  The design's (with a wheel or damper: the
        gyrostat's, see the module docstring).
    conditions : list of Condition  The diagram's, or with a pitch wheel the gyrostat's (in A, B).
    region_applies : bool  False with a pitch wheel: the diagram's region does not describe the design.
    roll_yaw_divergence : None, 'real' or 'oscillatory'  How an unstable roll-yaw pair grows.
    eigenvalues : list of complex or (N,) complex array  Every eigenvalue (rad/s), sorted by real then imaginary
        part (the rigid body's analytic roots as Python complex numbers).
    modes : list of core.linear.rigid_body.Mode  The rigid body's natural modes; empty with a wheel or damper.
    damping : Damping
    gyrostat : GyrostatLinearModel or None  The gyrostat's linear model, when there is a wheel or a damper.
    """

    model: str
    k: tuple
    classification: StabilityResult
    verdict: str
    pitch: str
    roll_yaw: str
    conditions: list
    region_applies: bool
    roll_yaw_divergence: str | None
    eigenvalues: Any
    modes: list
    damping: Damping
    gyrostat: GyrostatLinearModel | None = None


def has_wheel_or_damper(wheel_momentum_n_m_s: Any, damper: object) -> bool:
    """True unless the wheel is absent or zero and there is no damper (then the rigid body's answer)."""
    return damper is not None or (wheel_momentum_n_m_s is not None and any(v != 0.0 for v in wheel_momentum_n_m_s))


def rigid_damping(moments: Sequence[float] | np.ndarray, n_rad_s: float, model: str,
                  roots: Roots | None = None) -> Damping:
    """Damping of the rigid body without wheel or damper (either linear model), from its analytic roots.

    roots : core.linear.rigid_body.principal_roots of the design, if the caller has them already.
    """
    modes = rigid_damped_modes(moments, n_rad_s, model, roots=roots)
    slowest = min(m.decay_rate_1_s for m in modes)  # on-axis roots count as 0
    stable = slowest > EIGEN_TOL * n_rad_s
    return Damping(modes, stable, slowest, SETTLING_FACTOR / slowest if stable else None, [0.0, 0.0, 0.0], 0.0, None,
                   None)


def gyrostat_damping(gm: GyrostatLinearModel) -> Damping:
    """Damping of the gyrostat's linear model (its own figures)."""
    return Damping(gm.modes, gm.asymptotically_stable, gm.slowest_decay_rate_1_s, gm.settling_time_s,
                   [float(v) for v in gm.wheel_momentum_n_m_s], gm.wheel_parameter, gm.damper, gm.conditioning)


def block_eigenvalues(gm: GyrostatLinearModel) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (rad/s) of the roll-yaw and of the pitch block of the gyrostat's state matrix (the stiff
    damper's split found them already)."""
    if gm.block_eigenvalues is not None:
        return gm.block_eigenvalues
    a = np.asarray(gm.state_matrix)
    ry, pitch = (np.linalg.eigvals(a[np.ix_(ix, ix)]) for ix in block_states(gm.damper))
    return ry, pitch


def analyse_design(moments: Sequence[float] | np.ndarray, n_rad_s: float, model: str = "gravity_gradient",
                   wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: object = None) -> DesignAnalysis:
    """The linear stability of one design about LVLH (see the module docstring).

    Parameters
    ----------
    moments : (3,)  Principal moments Ix, Iy, Iz (kg m^2): a tuple of floats, or an array.
    n_rad_s : float  Mean motion (rad/s).
    model : 'gravity_gradient' or 'torque_free'  (a wheel or a damper needs gravity_gradient).
    wheel_momentum_n_m_s : (3,) or None  Pitch wheel [0, 0, hz] (N m s).
    damper : core.gyrostat RateDamper, SphericalDamper or None.

    Raises core.gyrostat's WheelNotAlongPitchError for a wheel off the pitch axis, and the damper's range errors.
    """
    kx, ky, kz = cast(tuple[float, float, float], k_parameters(*moments))  # floats (or numpy scalars) in and out
    result = classify(kx, ky, kz, model)
    if has_wheel_or_damper(wheel_momentum_n_m_s, damper):
        return _gyrostat_analysis(moments, n_rad_s, result, wheel_momentum_n_m_s, damper)
    roots = principal_roots(kx, ky, kz, n_rad_s, model)
    return DesignAnalysis(
        result.model, result.k, result, result.verdict, result.pitch, result.roll_yaw, result.conditions, True,
        result.roll_yaw_divergence, analytic_eigenvalue_list(kx, ky, kz, n_rad_s, model, roots),
        natural_modes(kx, ky, kz, n_rad_s, model, roots), rigid_damping(moments, n_rad_s, model, roots),
    )


def _gyrostat_analysis(moments: Any, n: float, result: StabilityResult, wheel: Any, damper: object) -> DesignAnalysis:
    """DesignAnalysis with a pitch wheel or a damper (see the module docstring)."""
    gm = gyrostat_linear_model(moments, n, wheel, damper)
    kx, ky, kz = result.k
    hz = float(gm.wheel_momentum_n_m_s[2])
    ry_eig, pitch_eig = block_eigenvalues(gm)
    if gm.damper is None:  # the undamped gyrostat's conditions
        _, ry_code = gyrostat_mode_codes(kx, ky, kz, gm.wheel_parameter)
        pitch, roll_yaw = result.pitch, VERDICTS[int(ry_code)]
    elif gm.block_verdicts is not None:  # a stiff damper: real parts of established sign
        roll_yaw, pitch = gm.block_verdicts
    else:
        pitch, roll_yaw = verdict_from_eigenvalues(pitch_eig, n), verdict_from_eigenvalues(ry_eig, n)
    if hz != 0.0:
        c = gyrostat_conditions(gm.moments_kg_m2, n, hz)  # of the undamped gyrostat, damper or not
        conditions = [Condition(name, CONDITION_EXPRESSIONS[name] + GYROSTAT_CONDITION_NOTE, float(getattr(c, name)),
                                bool(getattr(c, name) > BOUNDARY_TOL)) for name in CONDITION_EXPRESSIONS]
    else:
        conditions = result.conditions
    divergence = None
    if roll_yaw == "unstable":
        worst = ry_eig[int(np.argmax(ry_eig.real))]
        divergence = "real" if abs(worst.imag) <= EIGEN_TOL * n else "oscillatory"
    return DesignAnalysis(result.model, result.k, result, gm.verdict, pitch, roll_yaw, conditions, hz == 0.0,
                          divergence, gm.eigenvalues, [], gyrostat_damping(gm), gm)
