"""Right-hand sides of the nonlinear attitude simulator (numba, nogil, numpy's error model), tau = n t units.

State y = [q0, q1, q2, q3, w1, w2, w3] (+ [z] on an eccentric orbit) (+ [s] with a spherical damper): q the
scalar-first quaternion of A_B/LVLH, w = omega / n the inertial angular velocity in body axes over the mean
motion n. With ' = d/dtau:

    w1' = ex (w2 w3 - g c2 c3),  w2' = ey (w3 w1 - g c3 c1),  w3' = ez (w1 w2 - g c1 c2)
    q'  = 1/2 q (x) [0, w - rho o]

(Euler's equations with the GG torque 3 mu / r^3 c x (I c), docs/physics.md#dynamics), with Euler's inertia
ratios ex = (Iy - Iz) / Ix = -Kx, ey = (Iz - Ix) / Iy = Ky, ez = (Ix - Iy) / Iz = -Kz (Kx, Ky, Kz the
project's K parameters); c = A e1, o = A e3; g = 3 (a / r)^3 and rho = nu' / n the rate of LVLH. On a Kepler
orbit, with E the eccentric anomaly and M = M0 + tau the mean anomaly (M = E - e sin E, so
dE/dtau = 1 / (1 - e cos E)):

    a / r = 1 / (1 - e cos E),   nu' / n = sqrt(1 - e^2) / (1 - e cos E)^2.

E is carried as the bounded state z = E - M, z' = e cos E / (1 - e cos E), z(0) = e sin E0, one cosine per
evaluation instead of a Kepler solve. For e = 0 the state has 7 entries, rho = 1 and g = 3 exactly: the
circular case is the same arithmetic. c and o are computed from q / |q| (the quadratic forms are divided by
q.q), so the attitude flow does not depend on |q| and q' is homogeneous of degree 1 in q.

Extensions (the section "extensions"), decided per run by the flag ext[X_ON] so the plain path's arithmetic is
exactly the above: a constant wheel momentum h (body axes), I w' + w x (I w + h) = M; a rate damper
M = -D w_rel (w_rel = w - rho o); a spherical damper with three more states s = (omega_d - omega) / n after
the others (sphere: s' = -(c / (Jd n)) s - w x s - w', body torque c n s); disturbance torques from the tables
``terms`` (body or LVLH torques, or a dipole m in an LVLH field, as Fourier rows in the orbit angle
tau = n t) and ``plates`` (aerodynamic: drag along the velocity direction v = A e2 in body axes, circular
orbits; each plate's side of n.v = 0 held over a step by the integrator, core.integrators.switching); a
magnet and hysteresis rods (one state each) when ext has a magnetics block after its N_EXT entries
(core.integrators.magnetics_rhs, run as KIND_FULL). All torques enter over n^2 (N m / n^2 = kg m^2), momenta
over n (kg m^2). A new torque joins as a
term of the extension torque (_extension_torque) with its layout beside the others, and, when it needs a
right-hand side of its own, a KIND_* (rhs_kind, rhs_of and the stage calls of core.integrators.loop).
"""

import math
from typing import Any

import numpy as np
from numba import njit

from core.integrators.magnetics_rhs import magnetic_terms

NO_REFCOUNTS: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy", "_nrt": False}
"""numba options of a kernel compiled without reference counting (numba's _nrt flag): for functions that
allocate nothing and whose loops over array arguments keep count updates numba's pruning cannot remove."""

# ---------------------------------------------------------------- the rigid body

P_EULER_X, P_EULER_Y, P_EULER_Z, P_GG, P_E, P_M0, P_SQRT1ME2, P_IX, P_IY, P_IZ = range(10)
N_PARAMS = 10
"""Layout of the parameter vector: Euler's inertia ratios ex, ey, ez (module docstring: -Kx, Ky, -Kz); GG
switch (3.0 for the GG torque, 0.0 for none); eccentricity; mean anomaly at tau = 0 (rad); sqrt(1 - e^2); principal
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
    a1 = params[P_EULER_X] * (w2 * w3 - g * c2 * c3)
    a2 = params[P_EULER_Y] * (w3 * w1 - g * c3 * c1)
    a3 = params[P_EULER_Z] * (w1 * w2 - g * c1 * c2)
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


# ---------------------------------------------------------------- extensions: wheel, dampers, disturbances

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

PL_AREA, PL_NORMAL, PL_CENTER, PL_TWO_SIDED, PL_BRANCH, PL_SEEN = 0, 1, 4, 7, 8, 9
N_PLATE = 10
"""A row of ``plates``: 1/2 rho V^2 Cd A / n^2 (kg m), unit normal (3), centre from the centre of
mass (3, m), two-sided flag (1.0: projected area |n.v|, a box face pair; 0.0: max(0, n.v)); the branch: 0.0
to take the area's switch at each evaluation as just written, or +1.0 / -1.0 held by the integrator over a
step (core.integrators.switching): the area is then sigma (n.v) for a two-sided plate (the smooth continuation
of |n.v| from the side sigma), and n.v (sigma = +1, wetted) or 0 (sigma = -1) for a one-sided one; 1.0 once an
evaluation with a held branch saw sigma (n.v) < 0 (the face turned edge-on inside the step), else 0.0."""

KIND_PLAIN, KIND_GYROSTAT, KIND_FULL = 0, 1, 2
KINDS = (KIND_PLAIN, KIND_GYROSTAT, KIND_FULL)
"""The simulator's right-hand sides the integrator is compiled for, one specialisation each (core.integrators.loop):
the plain rigid body (rhs); a wheel, a rate damper and/or a spherical damper's three states
(rhs_gyrostat; the sphere is a run-time branch: a separate copy for runs without it measured
no faster); anything with disturbance torques (rhs_full's arithmetic, the other terms decided
at run time). rhs_kind(ext) picks one."""


def no_extensions() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
    ph_done, ca, sa = 0.0, 1.0, 0.0  # cos 0 = 1 and sin 0 = 0 exactly: constants (k = 0) need no call
    for r in range(terms.shape[0]):
        ph = terms[r, T_HARMONIC] * tau
        if ph != ph_done:  # rows of one harmonic (a dipole field's) share its cosine and sine
            ca, sa = math.cos(ph), math.sin(ph)
            ph_done = ph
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
        branch = plates[p, PL_BRANCH]
        if branch == 0.0:  # no branch held: the projected area's own switch, a kink where n.v = 0
            if plates[p, PL_TWO_SIDED] != 0.0:
                cosine = abs(cosine)
            elif cosine < 0.0:
                cosine = 0.0
        else:  # the held branch's smooth formula (equal to the above on its side of n.v = 0)
            if cosine * branch < 0.0:
                plates[p, PL_SEEN] = 1.0
            if plates[p, PL_TWO_SIDED] != 0.0:
                cosine *= branch
            elif branch < 0.0:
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


@njit(**NO_REFCOUNTS)
def rhs_disturbed(tau, y, params, ext, terms, plates, dy):
    """dy/dtau with disturbance torques and the wheel and dampers ext gives (KIND_FULL: ext[X_ON] and
    ext[X_DISTURBED] set): rhs_full's arithmetic in rhs_gyrostat's shape, c, o, 1 / q.q and rho computed once
    (rhs_full computes them twice, to the same values).

    Compiled without numba's reference counting (_nrt=False: it allocates nothing): the table loops kept
    increments and decrements of the array arguments' counts that its pruning could not remove, about a
    tenth of a disturbed step (benchmarks/RESULTS.md, per-step cost)."""
    a1, a2, a3, w1, w2, w3, rho, inv, c1, c2, c3, o1, o2, o3 = _rigid(tau, y, params, dy)
    t1, t2, t3 = _gyrostat_torque(w1, w2, w3, rho, o1, o2, o3, ext)
    d1, d2, d3 = _disturbance_torque(tau, y[0], y[1], y[2], y[3], inv, c1, c2, c3, o1, o2, o3, terms, plates)
    t1, t2, t3 = t1 + d1, t2 + d2, t3 + d3
    if ext.shape[0] > N_EXT:  # a magnet and rods (magnetics_rhs), which also writes the rods' x' into dy
        d1, d2, d3 = magnetic_terms(tau, y, ext, N_EXT, dy)
        t1, t2, t3 = t1 + d1, t2 + d2, t3 + d3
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
    """dy/dtau with every extension decided at run time; exactly rhs when ext[X_ON]
    is off, and exactly rhs_gyrostat for the runs without disturbances."""
    rhs(tau, y, params, dy)
    if ext[X_ON] != 0.0:
        _extensions(tau, y, params, ext, terms, plates, dy)
