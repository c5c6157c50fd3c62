"""Linearised attitude motion about the periodic pitch libration of an eccentric orbit.

Derivation. Attitude A_B/LVLH = R3(az) R2(ay) R1(ax) with ax, ay small and az = alpha(nu) + d, alpha
the periodic pitch solution (core.eccentric.pitch), nu the true anomaly. Write c = cos alpha,
s = sin alpha. To first order in ax, ay:

    A = [[c, s, s ax - c ay], [-s, c, c ax + s ay], [ay, -ax, 1]],

so the small rotation (ax, ay) about the LVLH-aligned axes has body components

    u = c ax + s ay,   v = -s ax + c ay      (ax = c u - s v,  ay = s u + c v).

The inertial angular velocity omega = B(alpha) alpha_dot + A [0, 0, nu_t] (core.attitude.frames) becomes, to
first order,

    omega_x = u_t - Omega v,   omega_y = v_t + Omega u,   omega_z = Omega = nu_t + az_t,

the circular-orbit kinematics with n replaced by the pitch's inertial rate Omega(t). The radial unit
vector in body axes is c_B = A e1 = (c, -s, ay), so the GG torque M = 3 mu / r^3 c_B x (I c_B) is

    Mx = -3 mu / r^3 (Iz - Iy) s ay,  My = 3 mu / r^3 (Ix - Iz) c ay,  Mz = -3 mu / r^3 (Iy - Ix) s c.

Euler's equations, linearised in u, v with omega_z = Omega:

    Ix (u_tt - Omega_t v - Omega v_t) + (Iz - Iy) Omega (v_t + Omega u) = Mx
    Iy (v_tt + Omega_t u + Omega u_t) + (Ix - Iz) Omega (u_t - Omega v) = My

and Iz Omega_t = Mz (the pitch equation). Change the variable to nu: r = p / k, k = 1 + e cos nu,
nu_t = N k^2, N = sqrt(mu / p^3), so x_t = nu_t x', x_tt = N^2 k^3 (k x'' + 2 k' x') with k' = -e sin nu,
3 mu / r^3 = 3 N^2 k^3, Omega = nu_t w with w = 1 + alpha', and Omega_t = -3 N^2 k^3 Kz s c. Divided
by Ix N^2 k^3 (resp. Iy N^2 k^3), with Kx = (Iz - Iy) / Ix, Ky = (Iz - Ix) / Iy, Kz = (Iy - Ix) / Iz:

    k u'' + 2 k' u' = -(Kx k w^2 + 3 Kx s^2) u - 3 (Kz + Kx) s c v + (1 - Kx) k w v'
    k v'' + 2 k' v' =  3 (Kz - Ky) s c u - (Ky k w^2 + 3 Ky c^2) v - (1 - Ky) k w u'
    k d''  + 2 k' d' = -3 Kz cos(2 alpha) d                       (pitch, from the pitch equation)

State x = [u, v, d, u', v', d'] (rad, rad/rad), x' = A(nu) x, A(nu) 2 pi-periodic
(core.eccentric.pitch.state_matrix_into). Checks: e = 0 and alpha = 0 give core.linear.rigid_body.state_matrix
in units of n (u = ax, v = ay there); tr A = 6 e sin nu / k, so det Phi = ((1 + e cos nu0) / k)^6
(Liouville). The roll-yaw multipliers do not depend on using (u, v) rather than (ax, ay): the
two differ by the 2 pi-periodic rotation R3(alpha(nu)).

Small e: about the nominal attitude instead (reference ``nominal``). Linearising about alpha = 0 keeps the
forcing of the pitch equation: k d'' - 2 e sin nu d' + 3 Kz d = 2 e sin nu, so x' = A(nu; 0, 0) x + b(nu)
with b = (0, 0, 0, 0, 0, 2 e sin nu / k), exact in e and first order in the angles (to first order in e
too it is docs/physics.md#eccentric-pitch's alpha'' + 3 Kz alpha = 2 e sin nu). It drops the O(alpha^2) terms that the
periodic reference keeps, so it is good while the forced libration 2 e / |3 Kz - 1| is small.
"""

import math
from dataclasses import dataclass

import numpy as np

from core._types import FloatArray, Real, Vector
from core._validate import finite_array
from core.body.inertia import k_parameters, principal_moments
from core.eccentric.pitch import (
    MAX_STEPS,
    ROWS_NOMINAL,
    RTOL,
    STATUS_OK,
    PeriodicPitch,
    integrate,
    periodic_pitch,
    pitch_solution,
    sort_multipliers,
    state_matrix_into,
)
from core.errors import InputError
from core.linear.state_space import StateSpace, state_space
from core.orbit import Orbit, radius_at, true_anomaly_at, true_anomaly_rate
from core.simulation.linear import check_times, check_torque
from core.simulation.results import TimeHistory

STATE_NAMES = ("u", "v", "d", "u_prime", "v_prime", "d_prime")
STATE_UNITS = ("rad", "rad", "rad", "rad/rad", "rad/rad", "rad/rad")
TWO_PI = 2.0 * math.pi
REFERENCES = ("periodic", "nominal")


def state_matrix(kx: float, ky: float, kz: float, eccentricity: float, nu: Real, alpha: Real,
                 alpha_prime: Real) -> FloatArray:
    """A(nu) (6x6, per rad of true anomaly) of the linearised motion about (alpha, alpha').

    Parameters
    ----------
    kx, ky, kz : float  Inertia ratios (dimensionless).
    eccentricity : float  e (dimensionless).
    nu : float or (N,) array  True anomaly (rad).
    alpha, alpha_prime : like nu  Pitch reference alpha (rad) and d alpha / d nu (rad/rad) there.

    Returns
    -------
    (6, 6) or (N, 6, 6) array
    """
    p = np.array([kz, eccentricity, kx, ky], dtype=float)
    nu_a, al, ap = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (nu, alpha, alpha_prime)))
    out = np.empty(nu_a.shape + (6, 6))
    flat = out.reshape(-1, 6, 6)
    for i, (x, a, b) in enumerate(zip(nu_a.ravel(), al.ravel(), ap.ravel(), strict=True)):
        state_matrix_into(p, float(x), float(a), float(b), flat[i])
    return out


@dataclass(frozen=True)
class EccentricLinearModel:
    """The linearised model about the periodic pitch solution over one orbit.

    Attributes
    ----------
    k : (kx, ky, kz)  Inertia ratios (dimensionless).
    eccentricity : float
    reference : core.eccentric.pitch.PeriodicPitch  The periodic solution (three-axis).
    nu_rad : (N,) array  True anomalies where A(nu) is sampled (rad).
    alpha_rad, alpha_prime : (N,) arrays  The reference there (rad, rad/rad).
    state_matrices : (N, 6, 6)  A(nu) at nu_rad (1/rad).
    monodromy : (6, 6)  Phi(2 pi).
    multipliers : (6,) complex  Its eigenvalues (pitch and roll-yaw together).
    systems : tuple of core.linear.state_space.StateSpace  x' = A(nu) x at each sample, y = x (the frozen
        systems of the periodic one, ' = d/dnu: A in 1/rad); a property.
    """

    k: tuple
    eccentricity: float
    reference: PeriodicPitch
    nu_rad: np.ndarray
    alpha_rad: np.ndarray
    alpha_prime: np.ndarray
    state_matrices: np.ndarray
    monodromy: np.ndarray
    multipliers: np.ndarray

    @property
    def systems(self) -> tuple[StateSpace, ...]:
        return tuple(state_space(a, state_names=STATE_NAMES) for a in self.state_matrices)


def _branch_or_raise(kz, e, three_axis):
    ref = periodic_pitch(kz, e, three_axis=three_axis)
    if not ref.found:
        raise InputError(
            f"no periodic pitch solution on the branch continued from the circular orbit at Kz = {kz:.6g}, "
            f"e = {e:.6g}: expected one to linearise about, found a fold of the branch or the resonance 3 Kz = 1"
        )
    return ref


def linear_model_eccentric(moments: Vector, eccentricity: float, samples: int = 13) -> EccentricLinearModel:
    """A(nu) at `samples` evenly spaced true anomalies over [0, 2 pi], and the monodromy matrix.

    Raises InputError when no periodic pitch solution exists on the continued branch.
    """
    m = principal_moments(moments)
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    e = float(eccentricity)
    ref = _branch_or_raise(kz, e, (kx, ky))
    nu = np.linspace(0.0, TWO_PI, int(samples))
    al, ap = pitch_solution(kz, e, ref.alpha_dot0, nu)
    a = state_matrix(kx, ky, kz, e, nu, al, ap)
    return EccentricLinearModel((kx, ky, kz), e, ref, nu, al, ap, a, ref.monodromy,
                                sort_multipliers(np.linalg.eigvals(ref.monodromy)))


def forcing(eccentricity: float, nu: Real) -> FloatArray:
    """b(nu) of the model about the nominal attitude: (0, 0, 0, 0, 0, 2 e sin nu / (1 + e cos nu)) (1/rad)."""
    nu = np.asarray(nu, dtype=float)
    b = np.zeros(nu.shape + (6,))
    b[..., 5] = 2.0 * eccentricity * np.sin(nu) / (1.0 + eccentricity * np.cos(nu))
    return b


def _advance(p, y, nu_from, nu_to, s0, rows=6):
    """Integrate [alpha, alpha', x] from nu_from to nu_to; the reference restarts exactly at each 2 pi k."""
    t = nu_from
    while t < nu_to:
        nxt = min(nu_to, (math.floor(t / TWO_PI + 1e-12) + 1.0) * TWO_PI)
        lo = t - math.floor(t / TWO_PI + 1e-12) * TWO_PI
        hi = lo + (nxt - t)
        status, _, _ = integrate(rows, p, y, lo, hi, RTOL, MAX_STEPS)
        if status != STATUS_OK:
            return False
        t = nxt
        if abs(t - round(t / TWO_PI) * TWO_PI) < 1e-12 * max(1.0, abs(t)):
            y[0], y[1] = 0.0, s0  # the reference is 2 pi-periodic: restart it on the orbit
    return True


def simulate_linear_eccentric(moments: Vector, orbit: Orbit, alpha0: Vector, alpha_dot0: Vector, t_s: Vector,
                              torque: str = "gravity_gradient", reference: str = "periodic") -> TimeHistory:
    """Time history of the linear model about the periodic pitch libration (eccentric orbit).

    reference ``nominal`` linearises about alpha = 0 with the eccentric forcing instead (small e; see
    the module docstring); it needs no periodic solution.

    alpha = (c u - s v, s u + c v, alpha_ref + d), with x = [u, v, d, u', v', d'] integrated from the
    initial state's deviation from the reference (see the module docstring). Outputs use the
    linearised kinematics and torque of the derivation.

    Parameters
    ----------
    moments : (3,) Ix, Iy, Iz (kg m^2).  orbit : Orbit (eccentric or circular).
    alpha0 : (3,) initial 1-2-3 angles (rad).  alpha_dot0 : (3,) their rates (rad/s).
    t_s : (N,) sample times from 0 (s).  torque : only ``gravity_gradient``.
    """
    m = principal_moments(moments)
    check_torque(torque)
    if torque != "gravity_gradient":
        raise InputError(f"the eccentric linear model includes the GG torque: expected torque gravity_gradient, "
                         f"found {torque!r}")
    t = check_times(t_s)
    a0 = finite_array(alpha0, "initial alpha (rad)", shape=(3,))
    ad0 = finite_array(alpha_dot0, "initial alpha_dot (rad/s)", shape=(3,))
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    e = float(orbit.eccentricity)
    if reference not in REFERENCES:
        raise InputError(f"reference must be one of {', '.join(REFERENCES)}; found {reference!r}")
    nominal = reference == "nominal"
    ref = None if nominal else _branch_or_raise(kz, e, None)
    s0 = 0.0 if ref is None else ref.alpha_dot0
    rows = ROWS_NOMINAL if nominal else 6
    p = np.array([kz, e, kx, ky])
    nu = np.asarray(true_anomaly_at(orbit, t))
    rate = np.asarray(true_anomaly_rate(orbit, nu))
    nu0 = float(nu[0])
    base = nu0 - math.floor(nu0 / TWO_PI) * TWO_PI
    al0, ap0 = (0.0, 0.0) if nominal else (float(v[-1]) for v in pitch_solution(kz, e, s0, np.array([0.0, base])))
    c, s = math.cos(al0), math.sin(al0)
    u, v = c * a0[0] + s * a0[1], -s * a0[0] + c * a0[1]
    axp, ayp, azp = ad0 / rate[0]
    y = np.array([al0, ap0, u, v, a0[2] - al0,
                  c * axp + s * ayp + ap0 * v, -s * axp + c * ayp - ap0 * u, azp - ap0])
    states = np.empty((t.size, 8))
    states[0] = y
    ok, reached = True, t.size
    for i in range(1, t.size):
        if not _advance(p, y, nu[i - 1], nu[i], s0, rows):
            ok, reached = False, i
            break
        states[i] = y
    states = states[:reached]
    nu, rate, t = nu[:reached], rate[:reached], t[:reached]
    al, ap = states[:, 0], states[:, 1]
    x = states[:, 2:]
    c, s = np.cos(al), np.sin(al)
    u, v, d, up, vp, dp = x.T
    ax, ay = c * u - s * v, s * u + c * v
    axp = c * up - s * vp - ap * ay
    ayp = s * up + c * vp + ap * ax
    alpha = np.stack([ax, ay, al + d], axis=-1)
    alpha_dot = np.stack([axp, ayp, ap + dp], axis=-1) * rate[:, None]
    omega_z = rate * (1.0 + ap + dp)
    big_omega = rate * (1.0 + ap)
    omega = np.stack([up * rate - big_omega * v, vp * rate + big_omega * u, omega_z], axis=-1)
    g = 3.0 * orbit.mu_m3_s2 / radius_at(orbit, nu) ** 3
    ix, iy, iz = m
    tq = np.stack([-g * (iz - iy) * s * ay, g * (ix - iz) * c * ay,
                   -g * (iy - ix) * (s * c + np.cos(2.0 * al) * d)], axis=-1)
    about = "the nominal attitude with the eccentric forcing" if nominal else "the periodic pitch libration"
    diagnostics: dict[str, object] = {"method": "DOP853 (compiled) in true anomaly, rtol 1e-13",
                                      "model": f"eccentric: linearised about {about}"}
    if ref is not None:
        diagnostics.update(reference_alpha_dot0=s0, reference_amplitude_rad=ref.amplitude_rad,
                           reference_max_multiplier_pitch=float(np.max(np.abs(ref.multipliers_pitch))))
    return TimeHistory(
        success=ok, status=0 if ok else -1,
        message=f"linear model about {about} (DOP853 in true anomaly)" if ok
        else "stopped: the linear integration failed",
        model="linear", torque=torque, time_s=t, alpha_rad=alpha, alpha_dot_rad_s=alpha_dot,
        omega_rad_s=omega, torque_n_m=tq,
        diagnostics=diagnostics,
    )

