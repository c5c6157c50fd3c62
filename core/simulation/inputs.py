"""Inputs shared by every time-history computation: checks, defaults, sample times, initial state.

A leaf module: core.simulation.linear (linear model, scipy reference) and core.simulation.nonlinear (the compiled
simulator) both import it and not each other. Units: s, rad, rad/s; tau = n t (rad).
"""

import math

import numpy as np
import numpy.typing as npt

from core._validate import finite_array, positive_float
from core.attitude.frames import a_123, omega_from_euler_rates, quaternion_from_dcm
from core.errors import DurationError, InputError
from core.integrators.kernels import N_PARAMS, P_E, P_EULER_X, P_EULER_Y, P_EULER_Z, P_GG, P_IX, P_IZ, P_M0, P_SQRT1ME2
from core.orbit import Orbit, eccentric_from_true, true_anomaly_rate

FloatArray = npt.NDArray[np.float64]

TORQUES = ("gravity_gradient", "none")
DEFAULT_RTOL = 3e-13
"""Default relative (and absolute, in tau units) tolerance of the nonlinear integration.

DOP853's global error grows about linearly with the tolerance. Over 100 orbits of the Lagrange
case (100, 200, 250) kg m^2, the worst regular motion tested (40 deg pitch libration) stays
within ~2e-9 rad of a 1e-13 reference at 3e-13 (8e-9 at 1e-12), a 4x margin on the 1e-8 rad
target, with Jacobi drift ~1e-11; the cost is ~15 % more steps than 1e-12 (steps ~ tol^-1/8)."""


def check_torque(torque: object) -> str:
    """Validate the torque model: one of TORQUES."""
    if torque not in TORQUES:
        raise InputError(f"torque must be one of {', '.join(TORQUES)}; found {torque!r}")
    return str(torque)


def sample_times(duration_s: float, samples: int) -> FloatArray:
    """Evenly spaced sample times from 0 to duration_s inclusive (s).

    Parameters
    ----------
    duration_s : float  Length of the run (s), positive.
    samples : int  Number of samples, at least 2 (t = 0 and the end).
    """
    d = positive_float(duration_s, "duration (s)", DurationError)
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise DurationError(f"samples must be an integer >= 2 (t = 0 and the end), found {samples!r}")
    return np.linspace(0.0, d, int(samples))


def check_times(t_s: npt.ArrayLike) -> FloatArray:
    """Sample times: finite, strictly increasing, starting at 0 (s)."""
    t = finite_array(t_s, "sample times (s)", error=DurationError)
    if t.ndim != 1 or t.size < 2:
        raise DurationError(f"need at least 2 sample times, found {t.size}")
    if t[0] != 0.0:
        raise DurationError(f"sample times must start at 0 s, found {t[0]:g} s")
    if not np.all(np.diff(t) > 0):
        raise DurationError("sample times must be strictly increasing")
    return t


def check_initial(alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Initial 1-2-3 angles (rad) and their rates (rad/s), each a finite (3,) array."""
    a0 = finite_array(alpha0, "initial alpha (rad)", shape=(3,))
    ad0 = finite_array(alpha_dot0, "initial alpha_dot (rad/s)", shape=(3,))
    return a0, ad0


def circular_only(orbit: Orbit) -> Orbit:
    """The orbit if it is a circular core.orbit.Orbit (the robustness simulations need one), else InputError."""
    if not isinstance(orbit, Orbit):
        raise InputError(f"orbit must be a core.orbit.Orbit, found {type(orbit).__name__}")
    if not orbit.is_circular:
        raise InputError(f"robustness simulations are for circular orbits: expected eccentricity 0, "
                         f"found {orbit.eccentricity:g}")
    return orbit


def initial_state(orbit: Orbit, alpha0: npt.ArrayLike, alpha_dot0: npt.ArrayLike) -> FloatArray:
    """State [q0..q3, omega / n] at t = 0 from 1-2-3 angles (rad) and their rates (rad/s).

    omega = B(alpha) alpha_dot + A_123(alpha) [0, 0, nu'(0)]: LVLH turns at nu'(0), which is n
    on a circular orbit. An eccentric orbit appends z = E0 - M0 = e sin E0 (rad), the state that
    carries the eccentric anomaly (core.integrators.kernels).
    """
    a0, ad0 = check_initial(alpha0, alpha_dot0)
    n = orbit.mean_motion_rad_s
    rate0 = n if orbit.is_circular else float(true_anomaly_rate(orbit, orbit.true_anomaly0_rad))
    q = quaternion_from_dcm(a_123(a0))
    w = omega_from_euler_rates(a0, ad0, rate0) / n
    parts = [q, w]
    if not orbit.is_circular:
        e = orbit.eccentricity
        parts.append(np.array([e * math.sin(float(eccentric_from_true(orbit.true_anomaly0_rad, e)))]))
    return np.ascontiguousarray(np.concatenate(parts), dtype=float)


def integration_params(moments: npt.ArrayLike, orbit: Orbit, torque: str) -> FloatArray:
    """Parameter vector of the compiled right-hand side (layout P_* of core.integrators.kernels).

    Parameters
    ----------
    moments : (3,) array  Principal moments Ix, Iy, Iz (kg m^2), already validated.
    orbit : Orbit  Circular or eccentric.
    torque : str  ``gravity_gradient`` or ``none``.
    """
    ix, iy, iz = (float(v) for v in np.asarray(moments, dtype=float))
    e = float(orbit.eccentricity)
    p = np.zeros(N_PARAMS)
    p[P_EULER_X], p[P_EULER_Y], p[P_EULER_Z] = (iy - iz) / ix, (iz - ix) / iy, (ix - iy) / iz
    p[P_GG] = 3.0 if torque == "gravity_gradient" else 0.0
    p[P_E] = e
    if e > 0.0:
        e0 = float(eccentric_from_true(orbit.true_anomaly0_rad, e))
        m0 = e0 - e * math.sin(e0)
        p[P_M0] = m0 - 2.0 * math.pi * math.floor(m0 / (2.0 * math.pi) + 0.5)
    p[P_SQRT1ME2] = math.sqrt(1.0 - e * e)
    p[P_IX:P_IZ + 1] = np.asarray(moments, dtype=float) / max(ix, iy, iz)
    return p


def relative_drift(max_deviation: float, first: float, max_abs: float) -> float:
    """Relative drift of a conserved quantity: max |J - J0| / max(|J0|, max |J|) (dimensionless).

    Parameters
    ----------
    max_deviation : float  max |J - J0| over the samples.
    first : float  J0, the value at t = 0.
    max_abs : float  max |J| over the samples.
    """
    return float(max_deviation / max(abs(first), max_abs, 1e-300))


def jacobi_relative_drift(jac: npt.NDArray[np.float64]) -> float:
    """:func:`relative_drift` of sampled Jacobi integral values (J, any unit)."""
    j0 = jac[0]
    return relative_drift(np.max(np.abs(jac - j0)), j0, float(np.max(np.abs(jac))))
