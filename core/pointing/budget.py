"""Pointing budget: the steady periodic response of the linear model to disturbance torques.

The linear model is x' = A x + B u(t), angles alpha = C x (rad), u the body torque (N m).
Every source is an orbit-periodic torque at the nominal attitude, a Fourier series
u = sum_k c_k cos(k n t) + s_k sin(k n t) (core.disturbances.models). Its steady periodic response is
exact for the linear model, with no simulation:

* k = 0 (constant): the static solution x = -A^-1 B c_0 (the static stiffness);
* k >= 1: x = Re[X e^{i k n t}] with X = (i k n E - A)^-1 B (c_k - i s_k) (frequency response).

It exists and attracts only if no mode is forced at its own frequency (an undamped mode at k n,
or a zero static stiffness at k = 0) and no mode diverges; otherwise the source is reported
``bounded = False`` with the mode named. The model is linear, so the response to all sources
together is the sum of the responses to each (superposition): the total's harmonics are the
sums of the sources' harmonics. Peaks and RMS are not additive and are computed from the sum.

Each disturbance is evaluated at the nominal attitude (body = LVLH): how a disturbance itself
changes with attitude (aerodynamic stiffness, the dipole turning with the body) is of second
order here and is left to the nonlinear check (:func:`nonlinear_check`), which integrates the
full dynamics with GG and every disturbance at the actual attitude.

The plant is an input (:class:`LinearPlant`), so a model with a wheel or a damper plugs in with
its own A, B and C; :func:`gravity_gradient_plant` builds the rigid body under GG with an
optional rate damper M = -D omega_rel.
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from types import SimpleNamespace
from typing import Any

import numpy as np
import numpy.typing as npt

from core._validate import finite_array, positive_float
from core.body.body_axes import vectors_to_given
from core.body.inertia import principal_moments
from core.errors import InputError
from core.gyrostat.linear import gyrostat_block_eigenvalues, stiff_static_stiffness
from core.gyrostat.model import (
    RateDamper,
    SphericalDamper,
    check_damper,
    check_wheel,
    gyrostat_state_matrix,
    state_names,
)
from core.linear.rigid_body import STATE_NAMES, natural_modes, state_matrix
from core.linear.state_space import StateSpace, attitude_system
from core.orbit import Orbit
from core.pointing.peaks import PEAK_SAMPLES, angles_at_instant, maximum_of_samples
from core.simulation.nonlinear import simulate_nonlinear

RESONANCE_RTOL = 1e-9
"""A mode is forced at its own frequency when |lambda - i k n| <= RESONANCE_RTOL * n."""
STATIC_STIFFNESS_RTOL = 1e-12
"""A mode's zero root is a zero static stiffness only where its axes' block of the stiffness matrix has a singular
value <= STATIC_STIFFNESS_RTOL n^2 (1/s^2); else it is a stiff damper's slow creep (-K / D)."""
SUPERPOSITION = (
    "Sources combine by superposition in the linear model: the total response is the sum of the responses "
    "to each source (static parts and each harmonic's cos and sin add); peaks and RMS do not add and are "
    "computed from the summed response."
)
AXES = ("x", "y", "z")
LINEAR_VALIDITY_RAD = 0.1
"""Beyond this largest angle (rad, ~5.7 deg) the budget notes that the linear model is only a rough guide
(second-order terms reach ~10 % of the angle)."""


@dataclass(frozen=True)
class LinearPlant:
    """A linear attitude model forced by body torques, with what the budget needs to know of its modes.

    Attributes
    ----------
    system : core.linear.state_space.StateSpace  x' = A x + B u, alpha = C x: A (1/s, 1/s^2 blocks), B the body
        torque (N m) to the state derivative, C the state to the three angles (rad); state_matrix, input_matrix
        and output_matrix are its A, B and C.
    mean_motion_rad_s : float  n (rad/s).
    modes : tuple of (name, eigenvalues (complex array), input axes)  Each mode's eigenvalues
        (rad/s) and the torque axes (0, 1, 2 = x, y, z) that force it.
    description : str
    stiffness_matrix : (3, 3) or None  With a stiff damper (core.gyrostat.stiff), S (1/s^2): A's angle block
        of the angle-acceleration rows; at rest a constant torque holds S alpha = -B_rates u. No damper enters
        it, so a 1e12 N m s rate damper has the static response of a 1 N m s one. None: -A^-1 B u as always.
    """

    system: StateSpace
    mean_motion_rad_s: float
    modes: tuple
    description: str
    stiffness_matrix: np.ndarray | None = None

    @property
    def state_matrix(self) -> np.ndarray:
        return self.system.A

    @property
    def input_matrix(self) -> np.ndarray:
        return self.system.B

    @property
    def output_matrix(self) -> np.ndarray:
        return self.system.C


def check_damping(rate_damping_n_m_s: npt.ArrayLike | None) -> np.ndarray:
    """Rate-damper coefficients D (N m s) per body axis, >= 0; None means no damper."""
    if rate_damping_n_m_s is None:
        return np.zeros(3)
    d = finite_array(np.broadcast_to(np.asarray(rate_damping_n_m_s, dtype=float), (3,)), "rate_damping_n_m_s",
                     shape=(3,))
    if np.any(d < 0):
        raise InputError(f"rate_damping_n_m_s must be >= 0 on every axis, found {d.tolist()}")
    return d


def gravity_gradient_plant(moments: npt.ArrayLike, n_rad_s: float,
                           rate_damping_n_m_s: npt.ArrayLike | None = None) -> LinearPlant:
    """Rigid body under linearised GG (core.linear.rigid_body.state_matrix), with an optional rate damper.

    The damper M = -D omega_rel, omega_rel ~ alpha_dot to first order, adds -D_i / I_i to the
    alpha_dot rows. Pitch (forced by Mz) and the roll-yaw pair (forced by Mx, My) stay
    decoupled; undamped modes carry the analytic roots of core.linear.rigid_body.natural_modes.
    """
    m = principal_moments(moments)
    n = positive_float(n_rad_s, "n_rad_s")
    d = check_damping(rate_damping_n_m_s)
    a = state_matrix(m, n)
    a[3:, 3:] -= np.diag(d / m)
    if not np.any(d):
        kx, ky, kz = (m[2] - m[1]) / m[0], (m[2] - m[0]) / m[1], (m[1] - m[0]) / m[2]
        lam = {md.name: md.eigenvalue for md in natural_modes(kx, ky, kz, n)}
        pm = {name: np.array([lam[name], -lam[name], np.conj(lam[name]), -np.conj(lam[name])]) for name in lam}
        desc = "rigid body, linearised gravity gradient about LVLH (undamped)"
    else:
        pitch = np.linalg.eigvals(a[np.ix_([2, 5], [2, 5])])
        ry = np.linalg.eigvals(a[np.ix_([0, 1, 3, 4], [0, 1, 3, 4])])
        ry = ry[np.argsort(-np.abs(ry), kind="stable")]
        pm = {"pitch": pitch, "roll_yaw_fast": ry[:2], "roll_yaw_slow": ry[2:]}
        desc = f"rigid body, linearised gravity gradient about LVLH, rate damper D = {d.tolist()} N m s"
    modes = (("pitch", pm["pitch"], (2,)), ("roll_yaw_fast", pm["roll_yaw_fast"], (0, 1)),
             ("roll_yaw_slow", pm["roll_yaw_slow"], (0, 1)))
    return LinearPlant(attitude_system(a, m, STATE_NAMES), n, modes, desc,
                       stiff_static_stiffness(a, m, n, 0.0, RateDamper(tuple(d.tolist()))))


def gyrostat_plant(moments: npt.ArrayLike, n_rad_s: float, wheel_momentum_n_m_s: npt.ArrayLike | None = None,
                   damper: object = None) -> LinearPlant:
    """The linear gyrostat (core.gyrostat.model: pitch wheel, rate or spherical damper) as a LinearPlant.

    A = core.gyrostat.model.gyrostat_state_matrix, B = core.gyrostat.model.torque_input_matrix, C picks the three
    angles. Its modes are the eigenvalues of the uncoupled blocks (core.gyrostat.model.block_states): pitch
    (forced by Mz) and roll-yaw (forced by Mx, My), the latter split by |lambda| into the fast pair
    and the rest (the slow pair, and the sphere's roll-yaw states with a spherical damper).
    """
    m = principal_moments(moments)
    n = positive_float(n_rad_s, "n_rad_s")
    damper = check_damper(damper)
    a = gyrostat_state_matrix(m, n, wheel_momentum_n_m_s, damper)
    ry, pitch = gyrostat_block_eigenvalues(a, m, n, float(check_wheel(wheel_momentum_n_m_s)[2]), damper)
    ry = ry[np.argsort(-np.abs(ry), kind="stable")]
    modes = (("pitch", pitch, (2,)), ("roll_yaw_fast", ry[:2], (0, 1)), ("roll_yaw_slow", ry[2:], (0, 1)))
    hz = float(check_wheel(wheel_momentum_n_m_s)[2])
    parts = [f"pitch wheel hz = {hz:g} N m s"] if hz else []
    if isinstance(damper, RateDamper):
        parts.append(f"rate damper D = {list(damper.coefficients_n_m_s)} N m s")
    elif isinstance(damper, SphericalDamper):
        parts.append(f"spherical damper Jd = {damper.inertia_kg_m2:g} kg m^2, c = {damper.coefficient_n_m_s:g} N m s")
    desc = "gyrostat, linearised gravity gradient about LVLH" + (", " + ", ".join(parts) if parts else "")
    return LinearPlant(attitude_system(a, m, state_names(damper)), n, modes, desc,
                       stiff_static_stiffness(a, m, n, hz, damper))


@dataclass(frozen=True)
class HarmonicResponse:
    """One orbit harmonic k of a source: its torque and the angles it drives.

    angle_k(t) = cos_rad cos(k n t) + sin_rad sin(k n t); k = 0 is the static part (sin 0).
    """

    harmonic: int
    frequency_rad_s: float
    torque_cos_n_m: np.ndarray
    torque_sin_n_m: np.ndarray
    cos_rad: np.ndarray
    sin_rad: np.ndarray

    @property
    def amplitude_rad(self) -> np.ndarray:
        """Amplitude per axis sqrt(cos^2 + sin^2) (rad); |static| for k = 0."""
        return np.hypot(self.cos_rad, self.sin_rad)

    @property
    def amplitude_deg(self) -> np.ndarray:
        return np.degrees(self.amplitude_rad)


@dataclass(frozen=True)
class SourceResponse:
    """Steady periodic response of the linear model to one source (or to all: the total).

    bounded : bool  False where a mode is forced at its own frequency, a static stiffness is
        zero, or a mode diverges; then reason says why, resonant_mode names the mode, and the
        angles are NaN.
    harmonics : tuple of HarmonicResponse  k = 0 (static) first, then k ascending.
    peak_rad : (3,)  max over an orbit of |alpha_i(t)| (rad).
    rms_rad : (3,)  RMS of alpha_i(t) over an orbit (rad).
    max_angle_rad : float  max over an orbit of |alpha(t)|, the small-angle rotation from the
        nominal attitude (rad).
    max_tilt_rad : float  max over an orbit of the tilt of the body x axis (nominally radial) off
        the local vertical, sqrt(alpha_y^2 + alpha_z^2) to first order: a turn about x itself
        (yaw about the vertical) does not tilt it (rad).
    """

    name: str
    kind: str
    bounded: bool
    reason: str | None
    resonant_mode: str | None
    harmonics: tuple
    peak_rad: np.ndarray
    rms_rad: np.ndarray
    max_angle_rad: float
    max_tilt_rad: float = math.nan

    @property
    def static_rad(self) -> np.ndarray:
        """The constant part of the angles (rad)."""
        return next((h.cos_rad for h in self.harmonics if h.harmonic == 0), np.zeros(3))

    @property
    def peak_deg(self) -> np.ndarray:
        return np.degrees(self.peak_rad)

    @property
    def rms_deg(self) -> np.ndarray:
        return np.degrees(self.rms_rad)

    @property
    def max_angle_deg(self) -> float:
        return math.degrees(self.max_angle_rad)

    @property
    def max_tilt_deg(self) -> float:
        return math.degrees(self.max_tilt_rad)


@dataclass(frozen=True)
class PointingBudget:
    """Per-source responses, their total, and what the computation assumed."""

    sources: tuple
    total: SourceResponse
    plant_description: str
    mean_motion_rad_s: float
    superposition: str = SUPERPOSITION
    notes: tuple = field(default_factory=tuple)


def angles_at(response: Any, t_s: npt.ArrayLike, n_rad_s: float) -> np.ndarray:
    """alpha(t) (N, 3) of a response's harmonics at times t_s (s) (rad)."""
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    out = np.zeros(t.shape + (3,))
    for h in response.harmonics:
        ph = h.harmonic * n_rad_s * t
        out += np.cos(ph)[:, None] * h.cos_rad + np.sin(ph)[:, None] * h.sin_rad
    return out


def axis_peaks(harmonics: Sequence[Any], n: float) -> tuple[np.ndarray, Callable[[float], Any], np.ndarray]:
    """(dense samples (PEAK_SAMPLES, 3) over the period 2 pi / n, n in rad/s; the one-instant evaluator; the (3,)
    peaks max_t |alpha_i(t)| (rad), 0 without a search on an axis no harmonic moves): the one peak search."""
    period = 2.0 * math.pi / n
    dense = angles_at(SimpleNamespace(harmonics=harmonics), np.arange(PEAK_SAMPLES) * (period / PEAK_SAMPLES), n)
    alpha = angles_at_instant(harmonics, n)
    moved = [any(h.cos_rad[i] or h.sin_rad[i] for h in harmonics) for i in range(3)]

    def axis_peak(i: int) -> float:
        return maximum_of_samples(np.abs(dense[:, i]), lambda s: abs(alpha(s)[i]), period)

    return dense, alpha, np.array([axis_peak(i) if moved[i] else 0.0 for i in range(3)])


def _summarise(name, kind, harmonics, n):
    """SourceResponse of bounded harmonics: peaks, RMS and the largest angle.

    The dense samples of the angles are evaluated once and serve every peak (each axis, the largest angle, the
    tilt); an axis the harmonics do not move has peak 0 without a search. The norms (dense and at one
    instant) are numpy's norm of a row, sqrt((x^2 + y^2) + z^2) and sqrt(y^2 + z^2), summed in that order.
    """
    period = 2.0 * math.pi / n
    dense, alpha, peaks = axis_peaks(harmonics, n)
    ms = sum((h.cos_rad**2 if h.harmonic == 0 else 0.5 * (h.cos_rad**2 + h.sin_rad**2)) for h in harmonics)
    rms = np.sqrt(ms) if harmonics else np.zeros(3)

    def norm(s):
        x, y, z = alpha(s)
        return math.sqrt((x * x + y * y) + z * z)

    def tilt_at(s):
        _, y, z = alpha(s)
        return math.sqrt(y * y + z * z)

    sq = [dense[:, i] * dense[:, i] for i in range(3)]
    big = maximum_of_samples(np.sqrt((sq[0] + sq[1]) + sq[2]), norm, period) if np.any(peaks) else 0.0
    tilt = maximum_of_samples(np.sqrt(sq[1] + sq[2]), tilt_at, period) if np.any(peaks[1:]) else 0.0
    return SourceResponse(name, kind, True, None, None, tuple(harmonics), peaks, rms, big, tilt)


def _unbounded(name, kind, harmonics, reason, mode):
    nan = np.full(3, np.nan)
    return SourceResponse(name, kind, False, reason, mode, tuple(harmonics), nan, nan, math.nan)


def _trouble(plant, k, torque_c, torque_s):
    """(reason, mode name) if harmonic k cannot reach a bounded steady response, else None."""
    n = plant.mean_motion_rad_s
    tol = RESONANCE_RTOL * n
    for name, lam, _axes in plant.modes:
        growth = float(np.max(np.real(lam)))
        if growth > tol:
            return ((f"the {name} mode diverges (growth rate {growth:.6g} 1/s): the linear model has no steady "
                    "response"), name)
    w = k * n
    for name, lam, axes in plant.modes:
        forced = any(torque_c[i] != 0.0 or torque_s[i] != 0.0 for i in axes)
        hit = np.any((np.abs(np.real(lam)) <= tol) & (np.abs(np.abs(np.imag(lam)) - w) <= tol))
        if hit and k == 0 and plant.stiffness_matrix is not None:
            sv = np.linalg.svd(plant.stiffness_matrix[np.ix_(axes, axes)], compute_uv=False)
            hit = float(np.min(sv)) <= STATIC_STIFFNESS_RTOL * n * n
        if forced and hit:
            if k == 0:
                return ((f"zero static stiffness: the {name} mode has a zero root, so a constant torque about "
                        f"{'/'.join(AXES[i] for i in axes)} has no steady angle"), name)
            return ((f"resonance: the undamped {name} mode is forced at its own frequency {w:.6g} rad/s "
                    f"(orbit harmonic {k})"), name)
    return None


def harmonic_response(plant: LinearPlant, k: int, torque_c: np.ndarray,
                      torque_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angles (cos_rad, sin_rad) of the steady response to c cos(k n t) + s sin(k n t) (N m): the system's steady
    state at k n for the phasor c - i s (core.linear.state_space.StateSpace.steady_state)."""
    system = plant.system
    w = k * plant.mean_motion_rad_s
    u = torque_c - 1j * torque_s if k else torque_c
    try:
        if k == 0 and plant.stiffness_matrix is not None:  # at rest: the static stiffness alone
            x = np.zeros(system.nstates)
            x[0:3] = np.linalg.solve(plant.stiffness_matrix, -(system.B[3:6] @ torque_c))
        else:
            x = system.steady_state(w, u)
    except np.linalg.LinAlgError:  # a neutral mode the torque does not force (checked by _trouble): leave it at 0
        x = system.least_squares_steady_state(w, u)
    p = system.output(x)
    return (p.real.copy(), -p.imag) if k else (np.real(p).copy(), np.zeros(3))


def source_response(plant: LinearPlant, name: str, kind: str,
                    torque_harmonics: dict[int, tuple[Any, Any]]) -> "SourceResponse":
    """SourceResponse of one source given as ``{k: (cos_n_m, sin_n_m)}`` at the nominal attitude."""
    n = plant.mean_motion_rad_s
    out = []
    problem = None
    for k in sorted(torque_harmonics):
        tc, ts = (np.asarray(v, dtype=float) for v in torque_harmonics[k])
        problem = problem or _trouble(plant, k, tc, ts)
        if problem is None:
            ac, as_ = harmonic_response(plant, k, tc, ts)
        else:
            ac = as_ = np.full(3, np.nan)
        out.append(HarmonicResponse(k, k * n, tc, ts, ac, as_))
    if problem is not None:
        return _unbounded(name, kind, out, *problem)
    return _summarise(name, kind, out, n)


def eccentricity_harmonics(moments: npt.ArrayLike, orbit: Orbit) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """The eccentric orbit's pitch forcing as an equivalent body torque ``{1: (cos, sin)}`` (N m).

    To first order in e, alpha'' + 3 Kz alpha = 2 e sin nu (' = d/dnu, PHYSICS.md) with
    nu = nu0 + n t: in time, Iz az'' + 3 n^2 (Iy - Ix) az = 2 e n^2 Iz sin(nu0 + n t), the
    torque 2 e n^2 Iz (sin nu0 cos n t + cos nu0 sin n t) about z. Its response through the
    frequency response at n is 2 e sin(nu) / (3 Kz - 1), exact for the linear model.
    """
    iz = float(principal_moments(moments)[2])
    amp = 2.0 * orbit.eccentricity * orbit.mean_motion_rad_s**2 * iz
    nu0 = orbit.true_anomaly0_rad
    return {1: (np.array([0.0, 0.0, amp * math.sin(nu0)]), np.array([0.0, 0.0, amp * math.cos(nu0)]))}


def _source_name(d, i):
    return d.name or f"{d.kind} {i}"


def design_plant(moments: npt.ArrayLike, n_rad_s: float, rate_damping_n_m_s: npt.ArrayLike | float | None = None,
                 wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: object = None) -> LinearPlant:
    """:func:`gravity_gradient_plant` (rigid body, optional rate damping), or with a wheel or a
    core.gyrostat.model damper :func:`gyrostat_plant`. rate_damping_n_m_s and damper are two ways to give a
    damper: not both."""
    wheel = check_wheel(wheel_momentum_n_m_s)
    if damper is None and not np.any(wheel):
        return gravity_gradient_plant(moments, n_rad_s, rate_damping_n_m_s)
    if damper is not None and rate_damping_n_m_s is not None:
        raise InputError("give the damper once: expected rate_damping_n_m_s or damper, found both")
    if damper is None and rate_damping_n_m_s is not None and np.any(check_damping(rate_damping_n_m_s)):
        damper = RateDamper(tuple(float(v) for v in check_damping(rate_damping_n_m_s)))
    return gyrostat_plant(moments, n_rad_s, wheel, damper)


def pointing_budget(moments: npt.ArrayLike, orbit: Orbit, disturbances: Sequence[Any], plant: LinearPlant | None = None,
                    rate_damping_n_m_s: npt.ArrayLike | float | None = None,
                    wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: object = None) -> "PointingBudget":
    """Steady pointing error per source and in total (see the module docstring).

    Parameters
    ----------
    moments : (3,)  Principal moments Ix, Iy, Iz (kg m^2).
    orbit : Orbit  Circular, or eccentric (then the eccentricity is its own source, named
        ``eccentricity``; the disturbances use the semi-major axis as the radius).
    disturbances : sequence of core.disturbances.models models.
    plant : LinearPlant or None  Default :func:`design_plant` of the damper and wheel.
    rate_damping_n_m_s : (3,) or float or None  Rate damper D (N m s), default plant only.
    wheel_momentum_n_m_s : (3,) or None  Pitch wheel [0, 0, hz] (N m s), default plant only.
    damper : core.gyrostat.model RateDamper, SphericalDamper or None  Default plant only.
    """
    if not isinstance(orbit, Orbit):
        raise InputError(f"orbit must be a core.orbit.Orbit, found {type(orbit).__name__}")
    m = principal_moments(moments)
    if plant is None:
        plant = design_plant(m, orbit.mean_motion_rad_s, rate_damping_n_m_s, wheel_momentum_n_m_s, damper)
    n = plant.mean_motion_rad_s
    forcing = [(_source_name(d, i), d.kind, d.harmonics(orbit)) for i, d in enumerate(disturbances)]
    notes = []
    if orbit.eccentricity > 0:
        forcing.append(("eccentricity", "eccentricity", eccentricity_harmonics(m, orbit)))
        notes.append("eccentricity: the LVLH frame's uneven rate forces pitch at orbit rate, first order in e "
                     "(2 e / (3 Kz - 1)); disturbances use the semi-major axis as the orbit radius")
    sources = tuple(source_response(plant, name, kind, h) for name, kind, h in forcing)
    total_torque: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for _, _, h in forcing:
        for k, (tc, ts) in h.items():
            c0, s0 = total_torque.get(k, (np.zeros(3), np.zeros(3)))
            total_torque[k] = (c0 + tc, s0 + ts)
    bad = next((s for s in sources if not s.bounded), None)
    if bad is not None:
        total = _unbounded("total", "total", [], f"{bad.name}: {bad.reason}", bad.resonant_mode)
    else:
        parts = []
        for k in sorted(total_torque):
            hs = [h for s in sources for h in s.harmonics if h.harmonic == k]
            parts.append(HarmonicResponse(k, k * n, *total_torque[k], sum(h.cos_rad for h in hs),
                                          sum(h.sin_rad for h in hs)))
        total = _summarise("total", "total", parts, n)
    if any(hasattr(d, "tabulated") for d in disturbances):
        notes.append("IGRF field: the Earth turns under the orbit, so the field is not orbit-periodic; its harmonics "
                     "are those of the first orbit from the epoch")
    notes.append("each disturbance is evaluated at the nominal attitude (body = LVLH)")
    if total.bounded and total.max_angle_rad > LINEAR_VALIDITY_RAD:
        notes.append(f"the largest angle {total.max_angle_rad:.3g} rad exceeds {LINEAR_VALIDITY_RAD:g} rad: the "
                     "linear model is only a rough guide there; run the nonlinear check")
    return PointingBudget(sources, total, plant.description, n, SUPERPOSITION, tuple(notes))


# --- nonlinear check ---------------------------------------------------------------------------

MAX_STEPS_PER_ORBIT = 2_000
"""Step attempts per orbit the nonlinear check may take (core.simulation.nonlinear's max_steps guard). A settled run
near the nominal attitude takes ~50 per orbit at rtol 1e-10; a tumbling body (a torque far beyond the GG
stiffness) takes without bound, and is stopped and reported (success False) instead."""
NONLINEAR_METHOD = ("core.simulation.nonlinear.simulate_nonlinear (compiled DOP853), rtol"
                    " {rtol:g} in tau = n t units, from {start}")


@dataclass(frozen=True)
class NonlinearCheck:
    """Steady angles of the nonlinear simulation beside the linear prediction.

    window : str  ``last orbit`` (damped: the motion has settled) or ``whole run`` (undamped:
        the bounded envelope of the motion from the linear steady state).
    peak_rad, rms_rad : (3,)  Over the window, |alpha_i| max and RMS (1-2-3 angles, rad).
    max_angle_rad : float  Largest rotation from LVLH over the window, 2 acos |q0| (rad).
    linear_peak_rad, linear_max_angle_rad : the budget's total (rad).
    """

    orbits: int
    damped: bool
    window: str
    success: bool
    message: str
    peak_rad: np.ndarray
    rms_rad: np.ndarray
    max_angle_rad: float
    linear_peak_rad: np.ndarray
    linear_max_angle_rad: float
    nfev: int
    method: str = ""

    @property
    def peak_deg(self) -> np.ndarray:
        return np.degrees(self.peak_rad)


def nonlinear_check(moments: npt.ArrayLike, orbit: Orbit, disturbances: Sequence[Any],
                    rate_damping_n_m_s: npt.ArrayLike | float | None = None, orbits: int = 20, rtol: float = 1e-10,
                    samples_per_orbit: int = 256, budget: "PointingBudget | None" = None, from_nominal: bool = False,
                    wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: object = None) -> NonlinearCheck:
    """Run the nonlinear dynamics with GG and the disturbances and report the steady angles.

    Starts at the linear steady state (the budget's total at t = 0), so with a damper only the
    nonlinear correction has to settle, or with from_nominal at the nominal attitude (body =
    LVLH, turning with it); the peaks are taken over the last orbit. Without a damper
    the motion does not settle and the peaks are the envelope over the whole run. The service's
    simulator, core.simulation.nonlinear.simulate_nonlinear, integrates it with the wheel, the damper (its
    states with the body's) and the disturbances at the actual attitude; circular orbits only.
    """
    if not isinstance(orbit, Orbit) or not orbit.is_circular:
        raise InputError("the nonlinear check is for circular orbits: expected eccentricity 0, found "
                         f"{getattr(orbit, 'eccentricity', orbit)!r}")
    if isinstance(orbits, bool) or not isinstance(orbits, (int, np.integer)) or not 1 <= orbits <= 200:
        raise InputError(f"orbits must be an integer from 1 to 200, found {orbits!r}")
    m = principal_moments(moments)
    n = orbit.mean_motion_rad_s
    wheel = check_wheel(wheel_momentum_n_m_s)
    damper = check_damper(damper)
    if damper is not None and rate_damping_n_m_s is not None:
        raise InputError("give the damper once: expected rate_damping_n_m_s or damper, found both")
    if damper is None and rate_damping_n_m_s is not None and np.any(check_damping(rate_damping_n_m_s)):
        damper = RateDamper(tuple(float(v) for v in check_damping(rate_damping_n_m_s)))
    if budget is None:
        budget = pointing_budget(m, orbit, disturbances, wheel_momentum_n_m_s=wheel, damper=damper)
    lin = budget.total
    if lin.bounded and not from_nominal:
        alpha0 = angles_at(lin, [0.0], n)[0]
        h = 1e-6 * 2.0 * math.pi / n
        rate0 = (angles_at(lin, [h], n)[0] - angles_at(lin, [-h], n)[0]) / (2.0 * h)
    else:
        alpha0 = rate0 = np.zeros(3)
    per = int(samples_per_orbit)
    t = np.linspace(0.0, 2.0 * math.pi * orbits / n, per * orbits + 1)
    options: dict[str, Any] = {}
    if np.any(wheel):
        options["wheel_momentum_n_m_s"] = wheel
    if damper is not None:
        options["damper"] = damper
    if disturbances:
        options["disturbances"] = tuple(disturbances)
    limit = MAX_STEPS_PER_ORBIT * int(orbits)
    hist = simulate_nonlinear(m, orbit, alpha0, rate0, t, rtol=rtol, max_steps=limit, **options)
    if isinstance(damper, RateDamper):
        damped = all(v > 0.0 for v in damper.coefficients_n_m_s)
    else:
        damped = isinstance(damper, SphericalDamper) and damper.coefficient_n_m_s > 0.0
    window = "last orbit" if damped else "whole run"
    start = "the nominal attitude" if from_nominal or not lin.bounded else "the linear steady state"
    method = NONLINEAR_METHOD.format(rtol=rtol, start=start)
    nfev = int(hist.diagnostics.get("nfev", 0))
    if not hist.success:
        nan = np.full(3, np.nan)
        return NonlinearCheck(int(orbits), damped, window, False,
                              f"stopped: {hist.message} (at most {MAX_STEPS_PER_ORBIT} steps per orbit); the motion "
                              "may be far from the linear regime (fast rotation or tumbling)",
                              nan, nan, math.nan, lin.peak_rad, lin.max_angle_rad, nfev, method)
    sel = slice(-(per + 1), None) if damped else slice(None)
    alpha = np.asarray(hist.alpha_rad)[sel]
    q = np.asarray(hist.quaternion)[sel]
    return NonlinearCheck(
        int(orbits), damped, window, True, str(hist.message), np.max(np.abs(alpha), axis=0),
        np.sqrt(np.mean(alpha[:-1] ** 2, axis=0)), float(np.max(2.0 * np.arccos(np.clip(np.abs(q[:, 0]), 0, 1)))),
        lin.peak_rad, lin.max_angle_rad, nfev, method,
    )


def budget_in_given_axes(budget: PointingBudget, dcm_body_from_given: npt.ArrayLike) -> PointingBudget:
    """The budget with its torques and angles in structure axes G instead of the principal axes P.

    A small rotation alpha of the principal axes from their nominal attitude (LVLH) is the same
    rotation of the given axes from theirs (A_G = D^T at nominal, D = dcm_body_from_given), with
    components alpha_G = D^T alpha_P: A_G = D^T (I - [alpha_P x]) = (I - [alpha_G x]) D^T
    (docs/physics.md#structure-axes). Every harmonic's torque and angles turn that way; the peaks and
    RMS per axis are recomputed from the turned harmonics (the largest angle and the tilt do not change).
    """
    def turn(v):
        return vectors_to_given(v, dcm_body_from_given)

    def source(s: SourceResponse) -> SourceResponse:
        harmonics = [HarmonicResponse(h.harmonic, h.frequency_rad_s, turn(h.torque_cos_n_m), turn(h.torque_sin_n_m),
                                      turn(h.cos_rad), turn(h.sin_rad)) for h in s.harmonics]
        if not s.bounded:
            return _unbounded(s.name, s.kind, harmonics, s.reason, s.resonant_mode)
        # the tilt is that of the principal x axis, the one LVLH's radial holds: it does not turn
        return replace(_summarise(s.name, s.kind, harmonics, budget.mean_motion_rad_s), max_tilt_rad=s.max_tilt_rad)

    notes = budget.notes + ("body_axes given: torques and angles in the given (structure) axes, the angles those "
                            "axes' small rotation from their nominal attitude",)
    return PointingBudget(tuple(source(s) for s in budget.sources), source(budget.total), budget.plant_description,
                          budget.mean_motion_rad_s, budget.superposition, notes)
