"""Compiled (numba) kernels of the nonlinear attitude simulator, in one module on purpose.

numba's on-disk cache (cache=True) is invalidated only when the file defining a function changes, not when a function
or constant it uses from another module does: kernels split over several files would keep running stale machine code
after an edit. So everything compiled lives here, but for the DOP853 tableau (published constants, checked against
scipy's by the tests), the clock (clock.monotonic_s, a call of clock_gettime that will not change) and magnetics_rhs
(a magnet's and hysteresis rods' terms, section 1b), whose sha256 is pinned here so that an edit there changes this
file too (a test compares): magnetics_rhs.py sha256 54610f20be8f480f9fbcf2a162778c34648521afa0bd5066a5f7d801df3c5ba5.
Every function is nogil, so threads run them in parallel (core.simulation.batch), and uses numpy's error model: a
division by zero gives inf or NaN, which the integrator reports as a status, instead of raising.

1. Equations of motion, tau = n t units (rhs). State y = [q0, q1, q2, q3, w1, w2, w3] (+ [z]
   on an eccentric orbit): q the scalar-first quaternion of A_B/LVLH, w = omega / n the inertial
   angular velocity in body axes over the mean motion n. With ' = d/dtau:

       w1' = kx (w2 w3 - g c2 c3),  w2' = ky (w3 w1 - g c3 c1),  w3' = kz (w1 w2 - g c1 c2)
       q'  = 1/2 q (x) [0, w - rho o]

   (Euler's equations with the GG torque 3 mu / r^3 c x (I c), docs/physics.md#dynamics), where
   kx = (Iy - Iz) / Ix, ky = (Iz - Ix) / Iy, kz = (Ix - Iy) / Iz; c = A e1, o = A e3;
   g = 3 (a / r)^3 and rho = nu' / n the rate of LVLH. On a Kepler orbit, with E the eccentric
   anomaly and M = M0 + tau the mean anomaly (M = E - e sin E, so dE/dtau = 1 / (1 - e cos E)):

       a / r = 1 / (1 - e cos E),   nu' / n = sqrt(1 - e^2) / (1 - e cos E)^2.

   E is carried as the bounded state z = E - M, z' = e cos E / (1 - e cos E), z(0) = e sin E0,
   one cosine per evaluation instead of a Kepler solve. For e = 0 the state has 7 entries,
   rho = 1 and g = 3 exactly: the circular case is the same arithmetic. c and o are computed from q / |q| (the
   quadratic forms are divided by q.q): the attitude flow does not depend on |q|, q' is homogeneous of degree 1 in q.

   Extensions (section 1b), decided per run by the flag ext[X_ON] so the plain path's arithmetic is exactly the above
   (rhs_full decides every term at run time; rhs_gyrostat is its arithmetic for runs without disturbances, KIND_*): a
   constant wheel momentum h (body axes), I w' + w x (I w + h) = M; a rate damper M = -D w_rel (w_rel = w - rho o); a
   spherical damper with three more states s = (omega_d - omega) / n after the others (sphere: s' = -(c / (Jd n)) s -
   w x s - w', body torque c n s); disturbance torques from the tables ``terms`` (body or LVLH torques, or a dipole m
   in an LVLH field, as Fourier rows in the orbit angle tau = n t) and ``plates`` (aerodynamic: drag along the
   velocity direction v = A e2 in body axes, circular orbits); a magnet and hysteresis rods (one state each) when ext
   has a magnetics block after its N_EXT entries (magnetics_rhs). All torques enter over n^2 (N m / n^2 = kg m^2),
   momenta over n (kg m^2).

2. Integrator (integrate): adaptive Dormand-Prince 8(5,3). The step, error norm, step-size
   control and initial step follow scipy's DOP853 (scipy/integrate/_ivp/rk.py, common.py;
   Hairer, Norsett and Wanner, "Solving ODEs I", Sec. II.4 and II.10), so a tolerance means what
   it means there. Sample times are filled from the 7th-order continuous extension (3 extra
   stages per step that holds a sample; scipy's Dop853DenseOutput), never by linear
   interpolation, so the number of samples does not limit the step size. After each accepted
   step |q| is projected back to 1. Trouble is a status code; max_steps and a deadline bound the work.
   One copy of the integrator is compiled per right-hand side (_specialised_integrator);
   integrate picks the copy from ext.

3. Running metrics for runs that keep no samples (update_metrics): max |alpha_x|, |alpha_y|,
   |alpha_z| (1-2-3 angles as core.attitude.frames.euler_123_from_dcm), the largest rotation from LVLH
   2 acos(|q0| / |q|) (overall and over a final window), when it last settled below a threshold,
   and on a circular orbit the Jacobi integral J / n^2 with the wheel's and sphere's terms
   (docs/physics.md#jacobi-integral): its first and last value, max |J - J0|, max |J| and the
   largest rise between samples (J never rises with a damper, up to integration error).

4. Time-history columns from stored states (history_columns): the quantities of
   core.simulation.linear.history_from_states (numpy, the reference the tests compare with) in one pass
   per sample; on an eccentric orbit the LVLH rate and radius come from the integrated E.
"""

import math

import numpy as np
from numba import njit

from core.integrators.clock import CHECK_MASK, monotonic_s
from core.integrators.dop853_tableau import E3, E5, INTERPOLATOR_POWER, N_STAGES, N_STAGES_EXTENDED, A, B, C, D
from core.integrators.magnetics_rhs import magnetic_terms

# ---------------------------------------------------------------- 1. equations of motion

P_KX, P_KY, P_KZ, P_GG, P_E, P_M0, P_SQRT1ME2, P_IX, P_IY, P_IZ = range(10)
N_PARAMS = 10
"""Layout of the parameter vector: Euler coefficients kx, ky, kz; GG switch (3.0 for the GG
torque, 0.0 for none); eccentricity; mean anomaly at tau = 0 (rad); sqrt(1 - e^2); principal
moments over the largest (for the Jacobi integral)."""

N_STATE = 7
"""States on a circular orbit: quaternion and w / n."""
I_Z = 7
"""Index of z = E - M, the extra state on an eccentric orbit (N_STATE + 1 entries)."""


@njit(cache=True, nogil=True, error_model="numpy")
def c_and_o(q0, q1, q2, q3, inv):
    """c = A e1 and o = A e3 of the quaternion q, times inv (1 / q.q, or 1.0 for a unit q).

    The first and third columns of core.attitude.frames.dcm_from_quaternion, the one place the
    compiled code turns a quaternion into them: c is the direction to the attracting centre
    (LVLH x) and o the orbit normal (LVLH z) in body axes. Returns (c1, c2, c3, o1, o2, o3).
    """
    c1 = (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3) * inv
    c2 = 2.0 * (q1 * q2 - q0 * q3) * inv
    c3 = 2.0 * (q1 * q3 + q0 * q2) * inv
    o1 = 2.0 * (q1 * q3 - q0 * q2) * inv
    o2 = 2.0 * (q2 * q3 + q0 * q1) * inv
    o3 = (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) * inv
    return c1, c2, c3, o1, o2, o3


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _kepler_rate(e, tau, y, params):
    """(e cos E, 1 / (1 - e cos E), rho = nu' / n) on an eccentric orbit, E from the state z."""
    ecos = e * math.cos(params[P_M0] + tau + y[I_Z])
    inv_u = 1.0 / (1.0 - ecos)
    return ecos, inv_u, params[P_SQRT1ME2] * inv_u * inv_u


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _rigid(tau, y, params, dy):
    """The rigid body's arithmetic (rhs): write q' (and z') into dy, return what the rest needs.

    Returns (a1, a2, a3, w1, w2, w3, rho, inv, c1, c2, c3, o1, o2, o3): the Euler equations'
    right-hand sides w' of the plain body, the rates w, the LVLH rate rho, 1 / q.q and c, o.
    """
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    w1, w2, w3 = y[4], y[5], y[6]
    e = params[P_E]
    if e == 0.0:
        rho, g = 1.0, params[P_GG]
    else:
        ecos, inv_u, rho = _kepler_rate(e, tau, y, params)
        g = params[P_GG] * inv_u * inv_u * inv_u
        dy[I_Z] = ecos * inv_u
    inv = 1.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    c1, c2, c3, o1, o2, o3 = c_and_o(q0, q1, q2, q3, inv)
    a1 = params[P_KX] * (w2 * w3 - g * c2 * c3)
    a2 = params[P_KY] * (w3 * w1 - g * c3 * c1)
    a3 = params[P_KZ] * (w1 * w2 - g * c1 * c2)
    r1 = w1 - rho * o1
    r2 = w2 - rho * o2
    r3 = w3 - rho * o3
    dy[0] = 0.5 * (-q1 * r1 - q2 * r2 - q3 * r3)
    dy[1] = 0.5 * (q0 * r1 + q2 * r3 - q3 * r2)
    dy[2] = 0.5 * (q0 * r2 + q3 * r1 - q1 * r3)
    dy[3] = 0.5 * (q0 * r3 + q1 * r2 - q2 * r1)
    return a1, a2, a3, w1, w2, w3, rho, inv, c1, c2, c3, o1, o2, o3


@njit(cache=True, nogil=True, error_model="numpy")
def rhs(tau, y, params, dy):
    """Write dy/dtau of the state y (7 or 8,) into dy (same shape); see the module docstring."""
    a1, a2, a3, _, _, _, _, _, _, _, _, _, _, _ = _rigid(tau, y, params, dy)
    dy[4] = a1
    dy[5] = a2
    dy[6] = a3


# ---------------------------------------------------------------- 1b. wheel, dampers, disturbances

(X_ON, X_INV_IX, X_INV_IY, X_INV_IZ, X_HX, X_HY, X_HZ, X_DX, X_DY, X_DZ, X_SPHERE, X_SPHERE_C, X_SPHERE_RATE,
 X_SPHERE_J, X_SPHERE_AT, X_IMAX, X_DISTURBED) = range(17)
N_EXT = 17
"""Layout of the extension vector ext: X_ON 1.0 when anything below is present (else the plain
rhs runs alone); 1 / Ix, 1 / Iy, 1 / Iz (1 / (kg m^2)); wheel h / n (kg m^2); rate damper D / n
(kg m^2); X_SPHERE 1.0 with a spherical damper, its c / n (kg m^2), c / (Jd n) (dimensionless),
Jd / Imax, and the index of its first state; Imax (kg m^2, the Jacobi integral's scale);
X_DISTURBED 1.0 when there are disturbance torques (no Jacobi integral then)."""

T_KIND, T_HARMONIC, T_COS, T_SIN, T_DIPOLE = 0, 1, 2, 5, 8
N_TERM = 11
"""A row of ``terms``: kind (TERM_BODY, TERM_LVLH or TERM_FIELD), harmonic k, cos (3), sin (3),
dipole (3). The vector cos cos(k tau) + sin sin(k tau) is a body torque / n^2 (TERM_BODY), an
LVLH torque / n^2 (TERM_LVLH, turned into body axes), or an LVLH magnetic field (T) whose torque
is m x (A B) with m = dipole / n^2 (TERM_FIELD). k = 0 rows are constants."""
TERM_BODY, TERM_LVLH, TERM_FIELD = 0.0, 1.0, 2.0

PL_AREA, PL_NORMAL, PL_CENTER, PL_TWO_SIDED = 0, 1, 4, 7
N_PLATE = 8
"""A row of ``plates``: 1/2 rho V^2 Cd A / n^2 (kg m), unit normal (3), centre from the centre of
mass (3, m), two-sided flag (1.0: projected area |n.v|, a box face pair; 0.0: max(0, n.v))."""

KIND_PLAIN, KIND_GYROSTAT, KIND_FULL = 0, 1, 2
KINDS = (KIND_PLAIN, KIND_GYROSTAT, KIND_FULL)
"""The right-hand sides the integrator is compiled for, one specialisation each (section 2):
the plain rigid body (rhs); a wheel, a rate damper and/or a spherical damper's three states
(rhs_gyrostat; the sphere is a run-time branch: a separate copy for runs without it measured
no faster); anything with disturbance torques (rhs_full's arithmetic, the other terms decided
at run time). rhs_kind(ext) picks one."""


def no_extensions():
    """(ext, terms, plates) of a plain run: the flag off and empty tables."""
    return np.zeros(N_EXT), np.zeros((0, N_TERM)), np.zeros((0, N_PLATE))


@njit(cache=True, nogil=True, error_model="numpy")
def rhs_kind(ext):
    """The KIND_* whose right-hand side integrates a run with the extension vector ext."""
    if ext[X_ON] == 0.0:
        return KIND_PLAIN
    if ext[X_DISTURBED] != 0.0:
        return KIND_FULL
    return KIND_GYROSTAT


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _disturbance_torque(tau, q0, q1, q2, q3, inv, c1, c2, c3, o1, o2, o3, terms, plates):
    """Body torque / n^2 of the tables ``terms`` and ``plates`` (layouts above) at tau = n t."""
    # A e2: the LVLH y axis (the velocity direction on a circular orbit) in body axes
    b1 = 2.0 * (q1 * q2 + q0 * q3) * inv
    b2 = (q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3) * inv
    b3 = 2.0 * (q2 * q3 - q0 * q1) * inv
    t1, t2, t3 = 0.0, 0.0, 0.0
    for r in range(terms.shape[0]):
        ph = terms[r, T_HARMONIC] * tau
        ca, sa = math.cos(ph), math.sin(ph)
        v1 = ca * terms[r, T_COS] + sa * terms[r, T_SIN]
        v2 = ca * terms[r, T_COS + 1] + sa * terms[r, T_SIN + 1]
        v3 = ca * terms[r, T_COS + 2] + sa * terms[r, T_SIN + 2]
        kind = terms[r, T_KIND]
        if kind == TERM_BODY:
            t1 += v1
            t2 += v2
            t3 += v3
        else:
            u1 = v1 * c1 + v2 * b1 + v3 * o1
            u2 = v1 * c2 + v2 * b2 + v3 * o2
            u3 = v1 * c3 + v2 * b3 + v3 * o3
            if kind == TERM_LVLH:
                t1 += u1
                t2 += u2
                t3 += u3
            else:
                m1, m2, m3 = terms[r, T_DIPOLE], terms[r, T_DIPOLE + 1], terms[r, T_DIPOLE + 2]
                t1 += m2 * u3 - m3 * u2
                t2 += m3 * u1 - m1 * u3
                t3 += m1 * u2 - m2 * u1
    # drag: torque sum_j r_j x (-a_j f_j v) = v x R, R = sum_j a_j f_j r_j
    rr1, rr2, rr3 = 0.0, 0.0, 0.0
    for p in range(plates.shape[0]):
        cosine = plates[p, PL_NORMAL] * b1 + plates[p, PL_NORMAL + 1] * b2 + plates[p, PL_NORMAL + 2] * b3
        if plates[p, PL_TWO_SIDED] != 0.0:
            cosine = abs(cosine)
        elif cosine < 0.0:
            cosine = 0.0
        af = plates[p, PL_AREA] * cosine
        rr1 += af * plates[p, PL_CENTER]
        rr2 += af * plates[p, PL_CENTER + 1]
        rr3 += af * plates[p, PL_CENTER + 2]
    t1 += b2 * rr3 - b3 * rr2
    t2 += b3 * rr1 - b1 * rr3
    t3 += b1 * rr2 - b2 * rr1
    return t1, t2, t3


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _gyrostat_torque(w1, w2, w3, rho, o1, o2, o3, ext):
    """Body torque / n^2 of the wheel, -w x h, and of the rate damper, -D (w - rho o)."""
    h1, h2, h3 = ext[X_HX], ext[X_HY], ext[X_HZ]
    t1 = -(w2 * h3 - w3 * h2) - ext[X_DX] * (w1 - rho * o1)
    t2 = -(w3 * h1 - w1 * h3) - ext[X_DY] * (w2 - rho * o2)
    t3 = -(w1 * h2 - w2 * h1) - ext[X_DZ] * (w3 - rho * o3)
    return t1, t2, t3


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _body_rates(a1, a2, a3, t1, t2, t3, y, ext, dy):
    """Write w' = a + M / I into dy[4:7] (M the extension torque / n^2), and with a spherical
    damper (ext[X_SPHERE]) its torque c n s on the body and the sphere's s' into dy[j:j+3]."""
    if ext[X_SPHERE] == 0.0:
        dy[4] = a1 + t1 * ext[X_INV_IX]
        dy[5] = a2 + t2 * ext[X_INV_IY]
        dy[6] = a3 + t3 * ext[X_INV_IZ]
        return
    w1, w2, w3 = y[4], y[5], y[6]
    j = int(ext[X_SPHERE_AT])
    s1, s2, s3 = y[j], y[j + 1], y[j + 2]
    cs = ext[X_SPHERE_C]
    b1 = a1 + (t1 + cs * s1) * ext[X_INV_IX]
    b2 = a2 + (t2 + cs * s2) * ext[X_INV_IY]
    b3 = a3 + (t3 + cs * s3) * ext[X_INV_IZ]
    dy[4] = b1
    dy[5] = b2
    dy[6] = b3
    rate = ext[X_SPHERE_RATE]
    dy[j] = -rate * s1 - (w2 * s3 - w3 * s2) - b1
    dy[j + 1] = -rate * s2 - (w3 * s1 - w1 * s3) - b2
    dy[j + 2] = -rate * s3 - (w1 * s2 - w2 * s1) - b3


@njit(cache=True, nogil=True, error_model="numpy")
def rhs_gyrostat(tau, y, params, ext, dy):
    """dy/dtau with a wheel, a rate damper and a spherical damper's states, each as ext gives it
    (KIND_GYROSTAT: no disturbances)."""
    a1, a2, a3, w1, w2, w3, rho, _, _, _, _, o1, o2, o3 = _rigid(tau, y, params, dy)
    t1, t2, t3 = _gyrostat_torque(w1, w2, w3, rho, o1, o2, o3, ext)
    _body_rates(a1, a2, a3, t1, t2, t3, y, ext, dy)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _extensions(tau, y, params, ext, terms, plates, dy):
    """Add the wheel, damper and disturbance terms to dy[4:7], which holds rhs's, and fill the
    sphere's s' (c, o and rho recomputed from y: the same values rhs used)."""
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    w1, w2, w3 = y[4], y[5], y[6]
    inv = 1.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    c1, c2, c3, o1, o2, o3 = c_and_o(q0, q1, q2, q3, inv)
    e = params[P_E]
    rho = 1.0
    if e != 0.0:
        _, _, rho = _kepler_rate(e, tau, y, params)
    t1, t2, t3 = _gyrostat_torque(w1, w2, w3, rho, o1, o2, o3, ext)
    if ext[X_DISTURBED] != 0.0:
        d1, d2, d3 = _disturbance_torque(tau, q0, q1, q2, q3, inv, c1, c2, c3, o1, o2, o3, terms, plates)
        t1, t2, t3 = t1 + d1, t2 + d2, t3 + d3
    if ext.shape[0] > N_EXT:  # a magnet and rods (magnetics_rhs), which also writes the rods' x' into dy
        d1, d2, d3 = magnetic_terms(tau, y, ext, N_EXT, dy)
        t1, t2, t3 = t1 + d1, t2 + d2, t3 + d3
    _body_rates(dy[4], dy[5], dy[6], t1, t2, t3, y, ext, dy)


@njit(cache=True, nogil=True, error_model="numpy")
def rhs_full(tau, y, params, ext, terms, plates, dy):
    """dy/dtau with every extension of section 1b decided at run time; exactly rhs when ext[X_ON]
    is off, and exactly rhs_gyrostat for the runs without disturbances."""
    rhs(tau, y, params, dy)
    if ext[X_ON] != 0.0:
        _extensions(tau, y, params, ext, terms, plates, dy)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _rhs_of(kind, tau, y, params, ext, terms, plates, dy):
    """Call the right-hand side of ``kind`` (KIND_*). For the calls made once per run or per
    sampled step; the stage loop of _specialised_integrator spells the branches out."""
    if kind == KIND_PLAIN:
        rhs(tau, y, params, dy)
    elif kind == KIND_GYROSTAT:
        rhs_gyrostat(tau, y, params, ext, dy)
    else:
        rhs_full(tau, y, params, ext, terms, plates, dy)


# ---------------------------------------------------------------- 2. DOP853 integrator

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
"""Step-size controller of scipy's RungeKutta: h_new = h * clip(SAFETY err^(-1/8), 0.2, 10)."""
ERROR_EXPONENT = -1.0 / 8.0
"""-1 / (q + 1) with q = 7, the order of DOP853's error estimator."""
MIN_STEP_ULPS = 10.0
"""A step shorter than 10 eps max(|tau|, 1), about scipy's 10 ulp of tau, counts as collapsed."""
EPS = float(np.finfo(float).eps)

STATUS_DONE = 0
STATUS_MAX_STEPS = 1
STATUS_STEP_COLLAPSE = 2
STATUS_NON_FINITE = 3
STATUS_WALL_TIME = 4

Q_SLICE = 4
"""The first Q_SLICE state components are the quaternion."""


@njit(cache=True, nogil=True, error_model="numpy")
def _all_finite(v):
    for i in range(v.shape[0]):
        if not math.isfinite(v[i]):
            return False
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _rms_scaled(v, scale):
    s = 0.0
    for i in range(v.shape[0]):
        r = v[i] / scale[i]
        s += r * r
    return math.sqrt(s / v.shape[0])


@njit(cache=True, nogil=True, error_model="numpy")
def _initial_step(kind, params, ext, terms, plates, t0, y0, f0, t_bound, rtol, atol, y1, f1, scale):
    """Hairer's starting step (scipy.integrate._ivp.common.select_initial_step), order 7."""
    n = y0.shape[0]
    interval = abs(t_bound - t0)
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = _rms_scaled(y0, scale)
    d1 = _rms_scaled(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    _rhs_of(kind, t0 + h0, y1, params, ext, terms, plates, f1)
    for i in range(n):
        y1[i] = f1[i] - f0[i]
    d2 = _rms_scaled(y1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, interval)


@njit(cache=True, nogil=True, error_model="numpy")
def _combine(coef, K, stages, out):
    """out = sum_{j < stages} coef[j] K[j]."""
    n = out.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(stages):
            acc += coef[j] * K[j, i]
        out[i] = acc


@njit(cache=True, nogil=True, error_model="numpy")
def _stage_state(y, h, K, s, ystage):
    """ystage = y + h sum_{j<s} A[s, j] K[j]."""
    n = y.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(s):
            acc += A[s, j] * K[j, i]
        ystage[i] = y[i] + h * acc


@njit(cache=True, nogil=True, error_model="numpy")
def _dense_coefficients(kind, t, h, y, y_new, K, ystage, F, params, ext, terms, plates):
    """Extra stages 13-15 and the 7 interpolant rows F (scipy's DOP853._dense_output_impl)."""
    n = y.shape[0]
    for s in range(N_STAGES + 1, N_STAGES_EXTENDED):
        _stage_state(y, h, K, s, ystage)
        _rhs_of(kind, t + C[s] * h, ystage, params, ext, terms, plates, K[s])
    for i in range(n):
        dy = y_new[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
    for r in range(INTERPOLATOR_POWER - 3):
        _combine(D[r], K, N_STAGES_EXTENDED, F[3 + r])
        for i in range(n):
            F[3 + r, i] *= h


@njit(cache=True, nogil=True, error_model="numpy")
def _dense_eval(x, y, F, out):
    """Interpolant at x = (t - t_old) / h in [0, 1] (scipy's Dop853DenseOutput, Horner form)."""
    n = y.shape[0]
    for i in range(n):
        acc = 0.0
        for r in range(INTERPOLATOR_POWER):
            acc += F[INTERPOLATOR_POWER - 1 - r, i]
            acc *= x if r % 2 == 0 else 1.0 - x
        out[i] = y[i] + acc


@njit(cache=True, nogil=True, error_model="numpy")
def _emit(k, tau_k, yk, params, ext, store, y_out, metrics):
    if store:
        for i in range(yk.shape[0]):
            y_out[k, i] = yk[i]
    else:
        update_metrics(k, tau_k, yk, params, ext, metrics)


def _specialised_integrator(kind):
    """The integrator (see integrate) compiled for the right-hand side ``kind`` (KIND_*) alone.

    ``kind`` is a constant of the closure, so numba prunes the branches on it and each
    right-hand side gets a stage loop of its own, calling it directly: the one loop that read
    every coefficient from ext and branched on its flags made a wheel's step 2.3x the rigid
    body's, for ~15 more flops per evaluation (benchmarks/RESULTS.md, per-step cost). numba's cache
    keeps the copies apart and reuses them across processes: its index key hashes the closure's
    cell, an int (a dispatcher there would carry a per-process uuid into the key, so the cache
    would never hit; tests/core/integrators/test_integrator_specialised.py checks this).
    """

    @njit(cache=True, nogil=True, error_model="numpy")
    def integrate_kind(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms, plates):
        """integrate (below), for the right-hand side ``kind`` only."""
        n = y0.shape[0]
        n_samples = tau.shape[0]
        K = np.empty((N_STAGES_EXTENDED, n))
        F = np.empty((INTERPOLATOR_POWER, n))
        y = y0.copy()
        y_new = np.empty(n)
        ystage = np.empty(n)
        yk = np.empty(n)
        scale = np.empty(n)
        err5 = np.empty(n)
        err3 = np.empty(n)
        f = np.empty(n)
        t = tau[0]
        t_bound = tau[n_samples - 1]
        _rhs_of(kind, t, y, params, ext, terms, plates, f)
        nfev = 1
        steps = 0
        rejected = 0
        norm_defect = 0.0
        _emit(0, tau[0], y, params, ext, store, y_out, metrics)
        k = 1
        if not (_all_finite(y) and _all_finite(f)):
            return STATUS_NON_FINITE, k, nfev, steps, rejected, norm_defect, t
        h_abs = _initial_step(kind, params, ext, terms, plates, t, y, f, t_bound, rtol, atol, ystage, yk, scale)
        nfev += 1
        if not (h_abs > 0.0 and math.isfinite(h_abs)):  # scaled norms overflowed (absurd tolerance)
            h_abs = 0.0
        status = STATUS_DONE
        while k < n_samples:
            min_step = MIN_STEP_ULPS * EPS * max(abs(t), 1.0)
            if h_abs < min_step:
                h_abs = min_step
            accepted = False
            was_rejected = False
            finite = True
            while not accepted:
                if steps + rejected >= max_steps:
                    status = STATUS_MAX_STEPS
                    break
                if (steps + rejected) & CHECK_MASK == 0 and monotonic_s() > deadline:
                    status = STATUS_WALL_TIME
                    break
                if not h_abs >= min_step:
                    status = STATUS_STEP_COLLAPSE if finite else STATUS_NON_FINITE
                    break
                t_new = t + h_abs
                if t_new > t_bound:
                    t_new = t_bound
                h = t_new - t
                h_abs = h
                for i in range(n):
                    K[0, i] = f[i]
                # the two hot calls spell out the choice of right-hand side: the same branches
                # in the inlined _rhs_of made every step ~40% dearer (benchmarks/RESULTS.md, per-step cost)
                for s in range(1, N_STAGES):
                    _stage_state(y, h, K, s, ystage)
                    if kind == KIND_PLAIN:
                        rhs(t + C[s] * h, ystage, params, K[s])
                    elif kind == KIND_GYROSTAT:
                        rhs_gyrostat(t + C[s] * h, ystage, params, ext, K[s])
                    else:  # rhs_full with ext[X_ON] set (rhs_kind), its extensions inlined: ~10% faster
                        rhs(t + C[s] * h, ystage, params, K[s])
                        _extensions(t + C[s] * h, ystage, params, ext, terms, plates, K[s])
                _combine(B, K, N_STAGES, y_new)
                for i in range(n):
                    y_new[i] = y[i] + h * y_new[i]
                if kind == KIND_PLAIN:
                    rhs(t_new, y_new, params, K[N_STAGES])
                elif kind == KIND_GYROSTAT:
                    rhs_gyrostat(t_new, y_new, params, ext, K[N_STAGES])
                else:
                    rhs(t_new, y_new, params, K[N_STAGES])
                    _extensions(t_new, y_new, params, ext, terms, plates, K[N_STAGES])
                nfev += N_STAGES
                # scipy DOP853._estimate_error_norm: h |e5|^2 / sqrt((|e5|^2 + 0.01 |e3|^2) n)
                _combine(E5, K, N_STAGES + 1, err5)
                _combine(E3, K, N_STAGES + 1, err3)
                e5 = 0.0
                e3 = 0.0
                for i in range(n):
                    sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    e5 += (err5[i] / sc) ** 2
                    e3 += (err3[i] / sc) ** 2
                if e5 == 0.0 and e3 == 0.0:
                    err = 0.0
                else:
                    err = h * e5 / math.sqrt((e5 + 0.01 * e3) * n)
                finite = _all_finite(y_new)
                if not math.isfinite(err):  # overflow of the scaled error: reject as hard as allowed
                    err = math.inf
                if finite and err < 1.0:
                    factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
                    if was_rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    accepted = True
                else:
                    factor = MIN_FACTOR if not finite else max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT)
                    h_abs *= factor
                    was_rejected = True
                    rejected += 1
            if not accepted:
                break
            steps += 1
            if tau[k] <= t_new:
                _dense_coefficients(kind, t, h, y, y_new, K, ystage, F, params, ext, terms, plates)
                nfev += N_STAGES_EXTENDED - N_STAGES - 1
                while k < n_samples and tau[k] <= t_new:
                    _dense_eval((tau[k] - t) / h, y, F, yk)
                    _emit(k, tau[k], yk, params, ext, store, y_out, metrics)
                    k += 1
            qn = 0.0
            for i in range(Q_SLICE):
                qn += y_new[i] * y_new[i]
            qn = math.sqrt(qn)
            norm_defect = max(norm_defect, abs(qn - 1.0))
            for i in range(n):
                y[i] = y_new[i]
                f[i] = K[N_STAGES, i]
            # q' is homogeneous of degree 1 in q (section 1), so rescaling q rescales it alike
            for i in range(Q_SLICE):
                y[i] /= qn
                f[i] /= qn
            t = t_new
        return status, k, nfev, steps, rejected, norm_defect, t

    return integrate_kind


_INTEGRATORS = tuple(_specialised_integrator(kind) for kind in KINDS)
integrate_plain, integrate_gyrostat, integrate_full = _INTEGRATORS


@njit(cache=True, nogil=True, error_model="numpy")
def integrate(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms, plates):
    """Integrate the attitude dynamics from tau[0] through the sample times tau, with the copy
    of the integrator compiled for the run's right-hand side (rhs_kind(ext)).

    Parameters
    ----------
    params : (N_PARAMS,) float array  Layout P_* of section 1.
    y0 : (7,) or more float array  State at tau[0] = 0: [q, w / n] (+ [z], eccentric orbit)
        (+ [s], spherical damper).
    tau : (N,) float array  Increasing sample times in tau = n t units (rad).
    rtol, atol : float  Tolerances of scipy's DOP853 error norm (tau units).
    max_steps : int  Stop with STATUS_MAX_STEPS after this many step attempts (accepted or
        rejected), so no input can make the loop run unbounded.
    deadline : float  Stop with STATUS_WALL_TIME once the monotonic clock passes it (s, read
        every clock.CHECK_EVERY attempts; inf: no wall-clock budget).
    store : bool  Write the samples into y_out; otherwise fold them into metrics.
    y_out : (N, len(y0)) or (1, len(y0)) float array  Output samples (unnormalised quaternion).
    metrics : (N_METRICS,) float array  Running metrics, used when not store (new_metrics).
    ext, terms, plates : (N_EXT,), (T, N_TERM), (P, N_PLATE) float arrays  Extensions of
        section 1b (no_extensions() for none).

    Returns
    -------
    (status, samples, nfev, steps, rejected, max_norm_defect, tau_reached) : samples is the
    number of sample times reached, max_norm_defect the largest | |q| - 1 | removed by the
    projection, tau_reached the end of the last accepted step.
    """
    kind = rhs_kind(ext)
    if kind == KIND_PLAIN:
        return integrate_plain(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms,
                               plates)
    if kind == KIND_GYROSTAT:
        return integrate_gyrostat(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext,
                                  terms, plates)
    return integrate_full(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms, plates)


# ---------------------------------------------------------------- 3. running metrics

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


# ---------------------------------------------------------------- 4. history columns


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
