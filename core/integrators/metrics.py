"""Running metrics and time-history columns of the nonlinear simulator (numba, nogil, numpy's error model).

Running metrics for runs that keep no samples (update_metrics, called by the loop for every sample): max
|alpha_x|, |alpha_y|, |alpha_z| (1-2-3 angles as core.attitude.frames.euler_123_from_dcm), the largest
rotation from LVLH 2 acos(|q0| / |q|) (overall and over a final window), when it last settled below a
threshold, and on a circular orbit the Jacobi integral J / n^2 with the wheel's and sphere's terms
(docs/physics.md#jacobi-integral): its first and last value, max |J - J0|, max |J| and the largest rise
between samples (J never rises with a damper, up to integration error).

Time-history columns from stored states (history_columns): the quantities of
core.simulation.linear.history_from_states (numpy, the reference the tests compare with) in one pass per
sample; on an eccentric orbit the LVLH rate and radius come from the integrated E.
"""

import math

from numba import njit

from core.integrators.rhs import (
    I_Z,
    P_E,
    P_GG,
    P_IX,
    P_IY,
    P_IZ,
    P_M0,
    P_SQRT1ME2,
    X_DISTURBED,
    X_HX,
    X_HY,
    X_HZ,
    X_IMAX,
    X_ON,
    X_SPHERE,
    X_SPHERE_AT,
    X_SPHERE_J,
    c_and_o,
)

# ---------------------------------------------------------------- running metrics

M_MAX_AX, M_MAX_AY, M_MAX_AZ, M_MAX_ROT, M_J0, M_MAX_DJ, M_MAX_J = range(7)
M_J_LAST, M_MAX_RISE, M_THRESHOLD, M_SETTLED_TAU, M_LAST_FROM_TAU, M_MAX_ROT_LAST = range(7, 13)
N_METRICS = 13
"""Metrics vector: max |alpha_x|, |alpha_y|, |alpha_z| and max rotation (rad); Jacobi J / n^2
(over the largest moment): first value, max |J - J0|, max |J|, last value, and the largest rise
J_k - J_(k-1) between consecutive samples (-inf with one sample). Set by metrics_vector.new_metrics, read:
M_THRESHOLD (rad) and M_LAST_FROM_TAU (tau). M_SETTLED_TAU: tau of the first sample from which
every later one turns at most M_THRESHOLD from LVLH (NaN: not settled by the end);
M_MAX_ROT_LAST: the largest rotation over the samples at tau >= M_LAST_FROM_TAU (rad)."""


@njit(cache=True, nogil=True, error_model="numpy")
def jacobi_over_n2(y, params, ext):
    """Jacobi integral over n^2 (kg m^2 over the largest moment): 1/2 wr.I wr + 3/2 c.I c - 1/2 o.I o,
    with a wheel - h.o / n and a spherical damper + 1/2 Jd |w + s - o|^2 (core.gyrostat.model.jacobi_integral)."""
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    c1, c2, c3, o1, o2, o3 = c_and_o(q0, q1, q2, q3, 1.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3))
    ix, iy, iz = params[P_IX], params[P_IY], params[P_IZ]
    r1, r2, r3 = y[4] - o1, y[5] - o2, y[6] - o3
    kin = 0.5 * (ix * r1 * r1 + iy * r2 * r2 + iz * r3 * r3)
    pot = 1.5 * (ix * c1 * c1 + iy * c2 * c2 + iz * c3 * c3)
    cen = 0.5 * (ix * o1 * o1 + iy * o2 * o2 + iz * o3 * o3)
    j = kin + pot - cen
    if ext[X_ON] != 0.0:
        j -= (ext[X_HX] * o1 + ext[X_HY] * o2 + ext[X_HZ] * o3) / ext[X_IMAX]
        if ext[X_SPHERE] != 0.0:
            k = int(ext[X_SPHERE_AT])
            d1, d2, d3 = r1 + y[k], r2 + y[k + 1], r3 + y[k + 2]
            j += 0.5 * ext[X_SPHERE_J] * (d1 * d1 + d2 * d2 + d3 * d3)
    return j


@njit(cache=True, nogil=True, error_model="numpy")
def update_metrics(k, tau_k, y, params, ext, metrics):
    """Fold sample number k (time tau_k, state y) into the metrics vector."""
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    norm = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    inv = 1.0 / (norm * norm)
    # entries of A_B/LVLH used by euler_123_from_dcm: d00, d10, d20 (= c), d22 (= o3) and d21
    d00, d10, d20, _, _, d22 = c_and_o(q0, q1, q2, q3, inv)
    d21 = 2.0 * (q2 * q3 - q0 * q1) * inv
    ay = math.atan2(d20, math.hypot(d00, d10))
    ax = math.atan2(-d21, d22)
    az = math.atan2(-d10, d00)
    metrics[M_MAX_AX] = max(metrics[M_MAX_AX], abs(ax))
    metrics[M_MAX_AY] = max(metrics[M_MAX_AY], abs(ay))
    metrics[M_MAX_AZ] = max(metrics[M_MAX_AZ], abs(az))
    rot = 2.0 * math.acos(min(1.0, abs(q0) / norm))
    metrics[M_MAX_ROT] = max(metrics[M_MAX_ROT], rot)
    if rot > metrics[M_THRESHOLD]:
        metrics[M_SETTLED_TAU] = math.nan
    elif math.isnan(metrics[M_SETTLED_TAU]):
        metrics[M_SETTLED_TAU] = tau_k
    if tau_k >= metrics[M_LAST_FROM_TAU]:
        metrics[M_MAX_ROT_LAST] = max(metrics[M_MAX_ROT_LAST], rot)
    if params[P_E] == 0.0 and params[P_GG] != 0.0 and ext[X_DISTURBED] == 0.0:
        j = jacobi_over_n2(y, params, ext)
        if k == 0:
            metrics[M_J0] = j
            metrics[M_MAX_DJ] = 0.0
            metrics[M_MAX_J] = abs(j)
        else:
            metrics[M_MAX_DJ] = max(metrics[M_MAX_DJ], abs(j - metrics[M_J0]))
            metrics[M_MAX_J] = max(metrics[M_MAX_J], abs(j))
            metrics[M_MAX_RISE] = max(metrics[M_MAX_RISE], j - metrics[M_J_LAST])
        metrics[M_J_LAST] = j


# ---------------------------------------------------------------- history columns


@njit(cache=True, nogil=True, error_model="numpy")
def history_columns(y, tau, params, moments, n, mu, a, singular_tol, q_out, alpha, alpha_dot, omega, torque, jac):
    """Fill the output arrays (N rows each) from states y (N, 7 or 8) at tau = n t (rad).

    Parameters
    ----------
    y : (N, 7) or (N, 8) array  [q, w / n] (+ [z]) as integrated.
    tau : (N,) array  Sample times n t (rad).
    params : (N_PARAMS,) array  As for the integration (layout P_*).
    moments : (3,) array  Ix, Iy, Iz (kg m^2).
    n : float  Mean motion (rad/s).  mu : float  Gravitational parameter (m^3/s^2).
    a : float  Semi-major axis (m).
    singular_tol : float  |cos(alpha_y)| below which the 1-2-3 angles are singular
        (core.attitude.frames.EULER_SINGULARITY_TOL, passed at run time so the cache never keeps a stale value).
    q_out, alpha, alpha_dot, omega, torque : (N, 4), (N, 3) x 4  Outputs: unit quaternion,
        angles (rad), their rates (rad/s), inertial rate (rad/s), GG torque (N m).
    jac : (N,) array  Jacobi integral (J), filled on a circular orbit with the GG torque.

    Returns
    -------
    (singular_samples, max_norm_error) : samples at the 1-2-3 singularity, and the largest
    | |q| - 1 | of the integrated quaternions.
    """
    ix, iy, iz = moments[0], moments[1], moments[2]
    e = params[P_E]
    gg_on = params[P_GG] != 0.0
    singular = 0
    norm_error = 0.0
    for k in range(y.shape[0]):
        qn = math.sqrt(y[k, 0] ** 2 + y[k, 1] ** 2 + y[k, 2] ** 2 + y[k, 3] ** 2)
        norm_error = max(norm_error, abs(qn - 1.0))
        q0, q1, q2, q3 = y[k, 0] / qn, y[k, 1] / qn, y[k, 2] / qn, y[k, 3] / qn
        q_out[k, 0], q_out[k, 1], q_out[k, 2], q_out[k, 3] = q0, q1, q2, q3
        # entries of core.attitude.frames.dcm_from_quaternion: c = (d00, d10, d20), o = (d02, d12, d22)
        d00, d10, d20, d02, d12, d22 = c_and_o(q0, q1, q2, q3, 1.0)
        d11 = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
        d21 = 2.0 * (q2 * q3 - q0 * q1)
        w1, w2, w3 = y[k, 4] * n, y[k, 5] * n, y[k, 6] * n
        omega[k, 0], omega[k, 1], omega[k, 2] = w1, w2, w3
        if e == 0.0:
            rate, radius = n, a
        else:
            u = 1.0 - e * math.cos(params[P_M0] + tau[k] + y[k, I_Z])
            rate, radius = n * params[P_SQRT1ME2] / (u * u), a * u
        cy = math.hypot(d00, d10)
        ay = math.atan2(d20, cy)
        # body rate relative to LVLH: omega - rate o, o = third column of A
        r1, r2, r3 = w1 - rate * d02, w2 - rate * d12, w3 - rate * d22
        if cy < singular_tol:
            singular += 1
            ax, az = math.atan2(d12, d11), 0.0
            axd = math.nan
            ayd = r2
        else:
            ax, az = math.atan2(-d21, d22), math.atan2(-d10, d00)
            cz, sz = d00 / cy, -d10 / cy
            axd = (cz * r1 - sz * r2) / cy
            ayd = sz * r1 + cz * r2
        alpha[k, 0], alpha[k, 1], alpha[k, 2] = ax, ay, az
        alpha_dot[k, 0], alpha_dot[k, 1], alpha_dot[k, 2] = axd, ayd, r3 - d20 * axd
        if gg_on:
            g = 3.0 * mu / radius**3
            torque[k, 0] = g * (iz - iy) * d10 * d20
            torque[k, 1] = g * (ix - iz) * d00 * d20
            torque[k, 2] = g * (iy - ix) * d00 * d10
        else:
            torque[k, 0], torque[k, 1], torque[k, 2] = 0.0, 0.0, 0.0
        if e == 0.0 and gg_on:
            # circular: rate = n, so r = omega - n o is w_r of the Jacobi integral
            kin = 0.5 * (ix * r1 * r1 + iy * r2 * r2 + iz * r3 * r3)
            pot = 1.5 * n * n * (ix * d00 * d00 + iy * d10 * d10 + iz * d20 * d20)
            cen = 0.5 * n * n * (ix * d02 * d02 + iy * d12 * d12 + iz * d22 * d22)
            jac[k] = kin + pot - cen
    return singular, norm_error
