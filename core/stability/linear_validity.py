"""Validity of the linear model: the amplitude at which each mode's frequency departs from it.

* :func:`pitch_linear_validity`: pitch amplitude at which the nonlinear frequency differs
  from n sqrt(3 Kz) by rel_error.
* :func:`roll_yaw_linear_validity`: the same per roll-yaw mode (fast, slow), each excited
  alone on its linear eigenvector.

The nonlinear frequencies come from zero crossings of simulations with
:func:`core.simulation.nonlinear.simulate_nonlinear`. Units: rad, rad/s, s.
"""

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.special import ellipk

from core._types import FloatArray
from core._validate import positive_float
from core.body.inertia import principal_moments
from core.errors import InputError
from core.linear.rigid_body import linear_model
from core.orbit import Orbit
from core.simulation.inputs import circular_only
from core.simulation.nonlinear import simulate_nonlinear

PITCH_REL_ERROR = 0.01
"""Default: the linear pitch frequency n sqrt(3 Kz) is 'off' when the nonlinear one differs by
more than 1 %."""

PITCH_PERIODS = 2
PITCH_SAMPLES_PER_PERIOD = 400
PITCH_RTOL = 1e-11
"""The nonlinear pitch period is measured from zero crossings of alpha_z over PITCH_PERIODS
periods. Near a crossing alpha_z'' = -(3/2) n^2 Kz sin(2 alpha_z) ~ 0, so linear
interpolation between samples errs by O(dt^3): with 400 samples per period and rtol 1e-11 the
frequency is good to ~1e-9 relative, far below the 1e-2 being resolved."""

PITCH_AMPLITUDE_TOL_RAD = 1e-4
PITCH_MAX_AMPLITUDE_RAD = math.radians(80.0)
"""Pure pitch motion is a pendulum in 2 alpha_z with its separatrix at alpha_z = 90 deg; the
search stays below 80 deg."""


def pitch_frequency_nonlinear(moments: npt.ArrayLike, orbit: Orbit, amplitude_rad: float, periods: int = PITCH_PERIODS,
                              samples_per_period: int = PITCH_SAMPLES_PER_PERIOD, rtol: float = PITCH_RTOL) -> float:
    """Nonlinear pitch frequency (rad/s) of the motion started at alpha = (0, 0, amplitude), at rest.

    With roll = yaw = 0 the nonlinear motion stays in pure pitch (an invariant set of the
    equations). The frequency is 2 pi / T with T from the first and last zero crossing of
    alpha_z (linear interpolation), crossings being half a period apart.
    """
    m = principal_moments(moments)
    orbit = circular_only(orbit)
    a = positive_float(amplitude_rad, "amplitude_rad")
    kz = (m[1] - m[0]) / m[2]
    if not kz > 0:
        raise InputError(f"pitch does not oscillate: expected Kz > 0 (Iy > Ix), found Kz = {kz:.6g}")
    w_lin = orbit.mean_motion_rad_s * math.sqrt(3.0 * kz)
    # the pendulum period grows with amplitude as 2 K(sin^2 a) / pi; simulate long enough
    stretch = 2.0 * ellipk(math.sin(min(a, PITCH_MAX_AMPLITUDE_RAD)) ** 2) / math.pi
    duration = (periods + 0.75) * 2.0 * math.pi / w_lin * stretch * 1.05
    n_samples = int(math.ceil((periods + 0.75) * samples_per_period * 1.05)) + 1
    t = np.linspace(0.0, duration, n_samples)
    h = simulate_nonlinear(m, orbit, np.array([0.0, 0.0, a]), np.zeros(3), t, rtol=rtol)
    period = _zero_crossing_period(h, 2, periods, "pitch")
    return 2.0 * math.pi / period


def _zero_crossing_period(h, axis, periods, what):
    """Period (s) of alpha[axis] from its first 2 periods + 1 zero crossings (linear
    interpolation between samples), crossings being half a period apart."""
    x = h.alpha_rad[:, axis]
    k = np.flatnonzero(np.signbit(x[:-1]) != np.signbit(x[1:]))
    if not h.success or k.size < 2 * periods + 1:
        raise InputError(f"{what} run found {k.size} zero crossings of alpha_{'xyz'[axis]}, expected at least "
                         f"{2 * periods + 1}: the motion is not a {what} oscillation at this amplitude")
    tc = h.time_s[k] - x[k] * (h.time_s[k + 1] - h.time_s[k]) / (x[k + 1] - x[k])
    tc = tc[: 2 * periods + 1]
    return 2.0 * (tc[-1] - tc[0]) / (tc.size - 1)


@dataclass(frozen=True)
class PitchLinearValidity:
    """Amplitude above which the linear pitch frequency n sqrt(3 Kz) is off by more than rel_error.

    linear_frequency_rad_s : float  n sqrt(3 Kz).
    rel_error : float  the threshold (0.01 = 1 %).
    amplitude_rad : float  the amplitude (rad) at which |w_nl / w_lin - 1| = rel_error, to
        amplitude_tol_rad; below it the linear frequency is good to rel_error.
    amplitude_tol_rad : float
    measured : tuple of (amplitude_rad, frequency_rad_s) at the increasing amplitudes tried
        (1, 2, 4, ... deg and the bisection points).
    """

    linear_frequency_rad_s: float
    rel_error: float
    amplitude_rad: float
    amplitude_tol_rad: float
    measured: tuple


def pitch_linear_validity(moments: npt.ArrayLike, orbit: Orbit, rel_error: float = PITCH_REL_ERROR,
                          amplitude_tol_rad: float = PITCH_AMPLITUDE_TOL_RAD, periods: int = PITCH_PERIODS,
                          rtol: float = PITCH_RTOL) -> PitchLinearValidity:
    """Pitch amplitude at which the nonlinear frequency departs from n sqrt(3 Kz) by rel_error.

    The nonlinear frequency is measured (:func:`pitch_frequency_nonlinear`) at 1, 2, 4, ...
    deg until the relative error exceeds rel_error, then bisected to amplitude_tol_rad.

    Raises
    ------
    InputError  if pitch does not oscillate (Kz <= 0) or the error is not reached below 80 deg.
    """
    m = principal_moments(moments)
    orbit = circular_only(orbit)
    rel = positive_float(rel_error, "rel_error")
    atol = positive_float(amplitude_tol_rad, "amplitude_tol_rad")
    kz = (m[1] - m[0]) / m[2]
    if not kz > 0:
        raise InputError(f"pitch does not oscillate: expected Kz > 0 (Iy > Ix), found Kz = {kz:.6g}")
    w_lin = orbit.mean_motion_rad_s * math.sqrt(3.0 * kz)
    measured = []

    def err(a):
        w = pitch_frequency_nonlinear(m, orbit, a, periods=periods, rtol=rtol)
        measured.append((a, w))
        return abs(w / w_lin - 1.0)

    amplitude = _amplitude_where_error_exceeds(err, rel, PITCH_MAX_AMPLITUDE_RAD, atol, "pitch")
    return PitchLinearValidity(w_lin, rel, amplitude, atol, tuple(sorted(measured)))


def _amplitude_where_error_exceeds(err, rel, max_amplitude_rad, atol, mode):
    """Amplitude (rad) at which err(amplitude) first exceeds rel: doubling from 1 deg up to
    max_amplitude_rad brackets it, then bisection to atol (rad). Raises InputError when the
    error stays within rel up to max_amplitude_rad."""
    lo, hi = 0.0, None
    a = math.radians(1.0)
    while a <= max_amplitude_rad:
        if err(a) > rel:
            hi = a
            break
        lo = a
        a *= 2.0
    if hi is None:
        if err(max_amplitude_rad) <= rel:
            raise InputError(f"the {mode} frequency stays within {rel:g} of the linear one up to "
                             f"{math.degrees(max_amplitude_rad):g} deg: expected a smaller rel_error, "
                             f"found {rel:g}")
        hi = max_amplitude_rad
    while hi - lo > atol:
        mid = 0.5 * (lo + hi)
        if err(mid) > rel:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


ROLL_YAW_MODES = ("roll_yaw_fast", "roll_yaw_slow")
ROLL_YAW_PERIODS = 2
ROLL_YAW_SAMPLES_PER_PERIOD = 400
ROLL_YAW_RTOL = 1e-11
ROLL_YAW_AMPLITUDE_TOL_RAD = 1e-4
ROLL_YAW_MAX_AMPLITUDE_RAD = math.radians(60.0)
"""A roll-yaw mode is excited alone by starting on its linear eigenvector (see
:func:`roll_yaw_mode_initial_state`); its nonlinear frequency is measured from the zero
crossings of the mode's dominant angle (alpha_x or alpha_y) over ROLL_YAW_PERIODS periods, as
for pitch. The search stays below 60 deg (the 1-2-3 angles are singular at alpha_y = 90 deg)."""


def _roll_yaw_modes(m, orbit):
    """The linear model and its roll-yaw modes, refusing a roll-yaw pair that does not oscillate
    (and a design whose pitch does not: the nonlinear coupling would excite it)."""
    n = orbit.mean_motion_rad_s
    lm = linear_model(m, n)
    modes = {md.name: md for md in lm.modes if md.name in ROLL_YAW_MODES}
    kx, ky, _ = lm.k
    bad = [md for md in modes.values() if not (md.frequency_rad_s > 0.0 and md.growth_rate_1_s <= 1e-9 * n)]
    fast, slow = modes["roll_yaw_fast"], modes["roll_yaw_slow"]
    if bad or not fast.frequency_rad_s > slow.frequency_rad_s * (1.0 + 1e-9):
        detail = ", ".join(f"{md.name}: lambda = {md.eigenvalue.real:.4g} + {md.eigenvalue.imag:.4g}i rad/s"
                           for md in modes.values())
        raise InputError(f"the roll-yaw modes are not two distinct stable oscillations (Kx = {kx:.6g}, Ky = {ky:.6g}; "
                         f"{detail}): expected KxKy > 0, 1 + 3Ky + KxKy > 0 and (1 + 3Ky + KxKy)^2 > 16 KxKy")
    kz = lm.k[2]
    if not kz > 0:
        raise InputError(f"pitch is not a stable oscillation (Kz = {kz:.6g}): the nonlinear roll-yaw motion excites "
                         f"pitch, which then leaves the linear regime, so the roll-yaw frequencies cannot be measured; "
                         f"expected Kz > 0 (Iy > Ix)")
    return lm, modes


def roll_yaw_oscillates(moments: npt.ArrayLike, orbit: Orbit) -> bool:
    """True when the roll-yaw pair is two distinct stable oscillations and Kz > 0 (roll_yaw_linear_validity applies)."""
    try:
        _roll_yaw_modes(principal_moments(moments), circular_only(orbit))
    except InputError:
        return False
    return True


def roll_yaw_mode_initial_state(moments: npt.ArrayLike, orbit: Orbit, mode: str,
                                amplitude_rad: float) -> tuple[FloatArray, FloatArray, int]:
    """Initial (alpha0, alpha_dot0, dominant axis) that excite one roll-yaw mode of the linear model.

    The eigenvector v of the eigenvalue +i w is rotated so its dominant angle (the larger of
    |v_x|, |v_y|) is real and positive and scaled so that angle's amplitude is amplitude_rad;
    the real part of v is the state at the mode's phase 0: the dominant angle at its maximum,
    the other angle at zero with its rate. Units rad, rad/s.
    """
    m = principal_moments(moments)
    orbit = circular_only(orbit)
    a = positive_float(amplitude_rad, "amplitude_rad")
    if mode not in ROLL_YAW_MODES:
        raise InputError(f"mode must be one of {', '.join(ROLL_YAW_MODES)}; found {mode!r}")
    lm, modes = _roll_yaw_modes(m, orbit)
    target = 1j * modes[mode].frequency_rad_s
    j = int(np.argmin(np.abs(lm.eigenvalues - target)))
    v = lm.eigenvectors[:, j]
    axis = int(np.argmax(np.abs(v[:2])))
    v = v * (a / v[axis])
    x = v.real
    return x[:3].copy(), x[3:].copy(), axis


def roll_yaw_frequency_nonlinear(moments: npt.ArrayLike, orbit: Orbit, mode: str, amplitude_rad: float,
                                 periods: int = ROLL_YAW_PERIODS, samples_per_period: int = ROLL_YAW_SAMPLES_PER_PERIOD,
                                 rtol: float = ROLL_YAW_RTOL) -> float:
    """Nonlinear frequency (rad/s) of one roll-yaw mode excited at amplitude_rad.

    Started on the mode's linear eigenvector (:func:`roll_yaw_mode_initial_state`); the
    frequency is 2 pi / T with T from the zero crossings of the dominant angle (linear
    interpolation), over ``periods`` periods. Raises InputError if the run does not cross zero
    often enough (the motion is no longer that oscillation).
    """
    m = principal_moments(moments)
    orbit = circular_only(orbit)
    alpha0, rate0, axis = roll_yaw_mode_initial_state(m, orbit, mode, amplitude_rad)
    _, modes = _roll_yaw_modes(m, orbit)
    w_lin = modes[mode].frequency_rad_s
    span = (periods + 0.75) * 1.3  # in linear periods: room for a frequency up to ~25 % lower
    t = np.linspace(0.0, span * 2.0 * math.pi / w_lin, int(math.ceil(span * samples_per_period)) + 1)
    h = simulate_nonlinear(m, orbit, alpha0, rate0, t, rtol=rtol)
    return 2.0 * math.pi / _zero_crossing_period(h, axis, periods, mode.replace("_", "-", 1))


@dataclass(frozen=True)
class RollYawModeValidity:
    """Amplitude above which one roll-yaw mode's linear frequency is off by more than rel_error.

    name : 'roll_yaw_fast' or 'roll_yaw_slow'.
    linear_frequency_rad_s : float  |Im lambda| of the linear model.
    dominant_axis : 'x' or 'y'  the angle with the larger amplitude in the mode, whose
        amplitude is amplitude_rad and whose zero crossings give the frequency.
    amplitude_rad : float  amplitude (rad) at which |w_nl / w_lin - 1| = rel_error, to amplitude_tol_rad.
    frequency_rad_s : float  the nonlinear frequency measured at amplitude_rad (rad/s).
    measured : tuple of (amplitude_rad, frequency_rad_s or nan when the run was no longer
        that oscillation), sorted by amplitude.
    """

    name: str
    linear_frequency_rad_s: float
    dominant_axis: str
    amplitude_rad: float
    frequency_rad_s: float
    measured: tuple


@dataclass(frozen=True)
class RollYawLinearValidity:
    """Both roll-yaw modes (fast, slow) and the settings they hold for."""

    rel_error: float
    amplitude_tol_rad: float
    periods: int
    rtol: float
    modes: tuple


def roll_yaw_linear_validity(moments: npt.ArrayLike, orbit: Orbit, rel_error: float = PITCH_REL_ERROR,
                             amplitude_tol_rad: float = ROLL_YAW_AMPLITUDE_TOL_RAD, periods: int = ROLL_YAW_PERIODS,
                             rtol: float = ROLL_YAW_RTOL) -> RollYawLinearValidity:
    """Per roll-yaw mode, the amplitude at which the nonlinear frequency departs from the linear one by rel_error.

    Like :func:`pitch_linear_validity`: the frequency (:func:`roll_yaw_frequency_nonlinear`)
    is measured at 1, 2, 4, ... deg until the relative error exceeds rel_error (a run that is
    no longer that oscillation counts as exceeding), then bisected to amplitude_tol_rad.

    Raises
    ------
    InputError  if the roll-yaw pair is not two distinct stable oscillations, pitch does not
        oscillate (Kz <= 0: the coupling would excite a diverging pitch), or a mode's error
        is not reached below 60 deg.
    """
    m = principal_moments(moments)
    orbit = circular_only(orbit)
    rel = positive_float(rel_error, "rel_error")
    atol = positive_float(amplitude_tol_rad, "amplitude_tol_rad")
    _, modes = _roll_yaw_modes(m, orbit)
    out = []
    for name in ROLL_YAW_MODES:
        w_lin = modes[name].frequency_rad_s
        measured: dict[float, float] = {}

        def err(a, name=name, w_lin=w_lin, measured=measured):
            try:
                w = roll_yaw_frequency_nonlinear(m, orbit, name, a, periods=periods, rtol=rtol)
            except InputError:
                w = math.nan
            measured[a] = w
            return abs(w / w_lin - 1.0) if math.isfinite(w) else math.inf

        amp = _amplitude_where_error_exceeds(err, rel, ROLL_YAW_MAX_AMPLITUDE_RAD, atol, name)
        w_at = roll_yaw_frequency_nonlinear(m, orbit, name, amp, periods=periods, rtol=rtol)
        axis = roll_yaw_mode_initial_state(m, orbit, name, amp)[2]
        out.append(RollYawModeValidity(name, w_lin, "xyz"[axis], amp, w_at, tuple(sorted(measured.items()))))
    return RollYawLinearValidity(rel, atol, int(periods), float(rtol), tuple(out))

