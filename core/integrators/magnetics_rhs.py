"""Compiled (numba) magnetics of the nonlinear simulator: hysteresis rods, a permanent magnet, the field.

The simulator's extension vector ``ext`` (core.integrators.kernels, section 1b) carries, after its
kernels.N_EXT entries, a magnetics block whose layout is below (built by core.magnetics.simulation).
The kernels' extensions (kernels._extensions) add :func:`magnetic_terms`'s torque to the others
before turning torques into rates; nothing here knows the integrator. kernels.py pins this file's
sha256 in its docstring (numba's cache follows the caller's file only): an edit here must update
it, which tests/core/integrators/test_magnetics_pin.py checks. Units as the kernels: tau = n t
(rad), torques over n^2 (kg m^2); the field in T, H in A/m.

Field along a circular orbit, LVLH components B_L(tau) (T), from one of two sources:

* FIELD_FOURIER: rows (k, cos (3), sin (3)), B_L = sum cos cos(k tau) + sin sin(k tau): exact for
  a centred dipole (degree 1 in the argument of latitude);
* FIELD_TABLE: a uniform table in tau from tau0 with spacing dtau, one polynomial per interval
  and component in s = (tau - tau_j) / dtau in [0, 1], coefficients c_0..c_d of s^0..s^d.

In body axes B = A B_L, and since A = A_B/LVLH turns with the rate w_r = w - o relative to LVLH,
dB/dtau = A dB_L/dtau - w_r x B.

Rods (Flatley and Henretty, "A magnetic hysteresis model", NASA CP-3299, 1995): the state is
x = B_rod / U (U a flux density per rod, the record's R_UNIT); H = (B . a) / mu0 along the rod's
unit axis a; the limiting loop is B = (2 Bs / pi) atan(k (H -+ Hc)) with k = tan(pi Br / (2 Bs)) / Hc,
whose slope as a function of B alone is (2 k Bs / pi) cos^2(pi B / (2 Bs)). A rod moving with dH/dtau >= 0 heads for the
ascending branch; its slope is that of the limiting loop at its B times ((H - H_L) / (2 Hc))^2,
H_L the H of the descending branch at that B (H_L = tan(pi B / (2 Bs)) / k - Hc; + Hc with
dH/dtau < 0). On a limiting branch, moving towards it, the factor is 1, so both branches are
solutions and no state inside the loop leaves it; the slope is never negative. The rod's moment
is m = B_rod V / mu0 along a; the torque on the body is (m_magnet + sum m_rod) x B.
"""

import math

import numpy as np
from numba import njit

MU0_H_M = 4e-7 * math.pi
"""Vacuum permeability mu0 (H/m), 4 pi 1e-7 (the SI value 1.25663706212e-6 differs by 5e-10)."""

# header of the magnetics block (offsets from its start)
(MB_FIELD, MB_RODS, MB_ROD_STATE, MB_MAGNET, MB_ROWS, MB_INTERVALS, MB_DEGREE, MB_TAU0, MB_DTAU,
 MB_RODS_AT, MB_FIELD_AT) = (0, 1, 2, 3, 6, 7, 8, 9, 10, 11, 12)
N_HEADER = 13
"""Header: field source (FIELD_*); rod count; index of the first rod state in y; magnet dipole / n^2
(3, A m^2 s^2); Fourier row count; table interval count, polynomial degree, tau0 and dtau (rad);
offsets of the rod records and of the field data from the block's start."""
FIELD_FOURIER, FIELD_TABLE = 0.0, 1.0

R_AXIS, R_TORQUE, R_HC, R_BS, R_K, R_UNIT, R_DIR, R_SEEN = 0, 3, 4, 5, 6, 7, 8, 9
N_ROD = 10
"""A rod record: unit axis (3, body axes); U V / (mu0 n^2) (torque per unit field per unit x over
n^2, A m^2 s^2); Hc (A/m); Bs (T); k (m/A); U, the flux density of one unit of the rod's state x = B / U (T);
the branch: 0.0 to take it from the sign of dH/dtau at each evaluation, +1.0 (rising) or -1.0 held by the
integrator over a step (see hold_rod_branches); 1.0 once an evaluation with a held branch saw dH/dtau of the
other sign (a reversal inside the step, even one whose rate has the same sign at both ends), else 0.0."""
N_ROW = 7
"""A Fourier row: harmonic k, cos (3), sin (3) (T)."""


@njit(cache=True, nogil=True, error_model="numpy")
def limiting_slope(b, bs, k):
    """dB/dH of the limiting loop at flux density b (T): (2 k Bs / pi) cos^2(pi b / (2 Bs)) (T m / A)."""
    c = math.cos(0.5 * math.pi * b / bs)
    return 2.0 * k * bs / math.pi * c * c


@njit(cache=True, nogil=True, error_model="numpy")
def rod_db_dh(h, rising, b, hc, bs, k):
    """Flatley-Henretty dB/dH (T m / A) at field h (A/m) and flux density b (T), H rising or not.

    rising : bool  dH/dt >= 0 (the state heads for the ascending branch B = (2 Bs/pi) atan(k (H - Hc))).
    The limiting slope is written with t = tan(pi b / (2 Bs)): cos^2 = 1 / (1 + t^2), one tan a call.
    """
    t = math.tan(0.5 * math.pi * b / bs)
    f = (h - t / k + (hc if rising else -hc)) / (2.0 * hc)
    return f * f * (2.0 * k * bs / math.pi) / (1.0 + t * t)


@njit(cache=True, nogil=True, error_model="numpy")
def rod_db_dt(h, dh_dt, b, hc, bs, k):
    """dB/dt (T per unit of t) of a rod at h (A/m), dh_dt (A/m per unit of t) and b (T)."""
    return rod_db_dh(h, dh_dt >= 0.0, b, hc, bs, k) * dh_dt


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def field_lvlh(tau, ext, at):
    """(B1, B2, B3, dB1/dtau, dB2/dtau, dB3/dtau) of the block at ext[at:] in LVLH components (T)."""
    f = at + int(ext[at + MB_FIELD_AT])
    v1, v2, v3, d1, d2, d3 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if ext[at + MB_FIELD] == FIELD_FOURIER:
        for r in range(int(ext[at + MB_ROWS])):
            j = f + r * N_ROW
            kh = ext[j]
            ca, sa = math.cos(kh * tau), math.sin(kh * tau)
            v1 += ca * ext[j + 1] + sa * ext[j + 4]
            v2 += ca * ext[j + 2] + sa * ext[j + 5]
            v3 += ca * ext[j + 3] + sa * ext[j + 6]
            d1 += kh * (ca * ext[j + 4] - sa * ext[j + 1])
            d2 += kh * (ca * ext[j + 5] - sa * ext[j + 2])
            d3 += kh * (ca * ext[j + 6] - sa * ext[j + 3])
        return v1, v2, v3, d1, d2, d3
    dtau = ext[at + MB_DTAU]
    x = (tau - ext[at + MB_TAU0]) / dtau
    last = int(ext[at + MB_INTERVALS]) - 1
    i = int(math.floor(x))
    if i < 0:
        i = 0
    elif i > last:
        i = last
    s = x - i
    deg = int(ext[at + MB_DEGREE])
    width = deg + 1
    base = f + i * 3 * width
    # Horner for the value and its derivative in s, per component
    for comp in range(3):
        c0 = base + comp * width
        p = ext[c0 + deg]
        dp = 0.0
        for j in range(deg - 1, -1, -1):
            dp = dp * s + p
            p = p * s + ext[c0 + j]
        if comp == 0:
            v1, d1 = p, dp / dtau
        elif comp == 1:
            v2, d2 = p, dp / dtau
        else:
            v3, d3 = p, dp / dtau
    return v1, v2, v3, d1, d2, d3


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def field_body(tau, y, ext, at):
    """Field in body axes (T) and its rate d/dtau (T/rad) at tau for the state y (unit or not).

    Returns (B1, B2, B3, dB1, dB2, dB3). The rows of A are built from q / |q|, as kernels.c_and_o.
    """
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    inv = 1.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    # columns of A_B/LVLH: c = A e1, b = A e2, o = A e3
    c1 = (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3) * inv
    c2 = 2.0 * (q1 * q2 - q0 * q3) * inv
    c3 = 2.0 * (q1 * q3 + q0 * q2) * inv
    b1 = 2.0 * (q1 * q2 + q0 * q3) * inv
    b2 = (q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3) * inv
    b3 = 2.0 * (q2 * q3 - q0 * q1) * inv
    o1 = 2.0 * (q1 * q3 - q0 * q2) * inv
    o2 = 2.0 * (q2 * q3 + q0 * q1) * inv
    o3 = (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) * inv
    v1, v2, v3, d1, d2, d3 = field_lvlh(tau, ext, at)
    f1 = c1 * v1 + b1 * v2 + o1 * v3
    f2 = c2 * v1 + b2 * v2 + o2 * v3
    f3 = c3 * v1 + b3 * v2 + o3 * v3
    # circular orbit: the LVLH rate is 1 about o (tau units)
    r1, r2, r3 = y[4] - o1, y[5] - o2, y[6] - o3
    g1 = c1 * d1 + b1 * d2 + o1 * d3 - (r2 * f3 - r3 * f2)
    g2 = c2 * d1 + b2 * d2 + o2 * d3 - (r3 * f1 - r1 * f3)
    g3 = c3 * d1 + b3 * d2 + o3 * d3 - (r1 * f2 - r2 * f1)
    return f1, f2, f3, g1, g2, g3


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def magnetic_terms(tau, y, ext, at, dy):
    """Magnetic torque / n^2 (body axes) of the magnet and the rods, and the rods' x' into dy.

    Returns (t1, t2, t3); the caller adds them to the body's equations as the other torques.
    """
    f1, f2, f3, g1, g2, g3 = field_body(tau, y, ext, at)
    m1, m2, m3 = ext[at + MB_MAGNET], ext[at + MB_MAGNET + 1], ext[at + MB_MAGNET + 2]
    rods = at + int(ext[at + MB_RODS_AT])
    first = int(ext[at + MB_ROD_STATE])
    for r in range(int(ext[at + MB_RODS])):
        j = rods + r * N_ROD
        a1, a2, a3 = ext[j + R_AXIS], ext[j + R_AXIS + 1], ext[j + R_AXIS + 2]
        unit = ext[j + R_UNIT]
        x = y[first + r]
        h = (a1 * f1 + a2 * f2 + a3 * f3) / MU0_H_M
        dh = (a1 * g1 + a2 * g2 + a3 * g3) / MU0_H_M
        branch = ext[j + R_DIR]
        if branch == 0.0:
            rising = dh >= 0.0
        else:
            rising = branch > 0.0
            if dh * branch < 0.0:
                ext[j + R_SEEN] = 1.0
        dy[first + r] = rod_db_dh(h, rising, x * unit, ext[j + R_HC], ext[j + R_BS], ext[j + R_K]) * dh / unit
        moment = ext[j + R_TORQUE] * x
        m1 += moment * a1
        m2 += moment * a2
        m3 += moment * a3
    return m2 * f3 - m3 * f2, m3 * f1 - m1 * f3, m1 * f2 - m2 * f1


@njit(cache=True, nogil=True, error_model="numpy")
def rod_count(ext, at):
    """Rods with a state in the block at ext[at:] (0 without a block)."""
    if ext.shape[0] <= at:
        return 0
    return int(ext[at + MB_RODS])


@njit(cache=True, nogil=True, error_model="numpy")
def rod_field_rates(tau, y, ext, at, out):
    """dH/dtau (A/m per rad) of each rod at tau for the state y into out (R,)."""
    _, _, _, g1, g2, g3 = field_body(tau, y, ext, at)
    rods = at + int(ext[at + MB_RODS_AT])
    for r in range(int(ext[at + MB_RODS])):
        j = rods + r * N_ROD
        out[r] = (ext[j] * g1 + ext[j + 1] * g2 + ext[j + 2] * g3) / MU0_H_M


@njit(cache=True, nogil=True, error_model="numpy")
def hold_rod_branches(rates, ext, at):
    """Hold each rod's branch at the sign of its dH/dtau in rates (R,), rising at 0 (as rod_db_dt decides).

    Over a step the integrator keeps the branches held, so that the right-hand side is smooth inside the
    step; where a rate changes sign, the step ends at that reversal (core.integrators.loop) and the branch
    turns there: the model's switch exactly, without the kink that DOP853's error estimate rejects steps over.
    """
    rods = at + int(ext[at + MB_RODS_AT])
    for r in range(rates.shape[0]):
        ext[rods + r * N_ROD + R_DIR] = 1.0 if rates[r] >= 0.0 else -1.0


@njit(cache=True, nogil=True, error_model="numpy")
def rod_seen(ext, at, r, clear):
    """Whether an evaluation since the last clear saw rod r's dH/dtau against its held branch; clear resets it."""
    j = at + int(ext[at + MB_RODS_AT]) + r * N_ROD + R_SEEN
    seen = ext[j] != 0.0
    if clear:
        ext[j] = 0.0
    return seen


@njit(cache=True, nogil=True, error_model="numpy")
def rod_branch(ext, at, r):
    """The branch held for rod r: +1.0 rising, -1.0 falling, 0.0 none held."""
    return ext[at + int(ext[at + MB_RODS_AT]) + r * N_ROD + R_DIR]


@njit(cache=True, nogil=True, error_model="numpy")
def set_rod_branch(ext, at, r, branch):
    """Hold branch (+1.0 or -1.0) for rod r."""
    ext[at + int(ext[at + MB_RODS_AT]) + r * N_ROD + R_DIR] = branch


@njit(cache=True, nogil=True, error_model="numpy")
def magnetic_columns(y, tau, ext, at, field_out, rod_b_out, rod_h_out):
    """Per stored sample (rows of y (N, len), tau (N,)): the field in body axes (T) into field_out
    (N, 3), each rod's B (T) and H (A/m) into rod_b_out and rod_h_out (N, R)."""
    rods = at + int(ext[at + MB_RODS_AT])
    first = int(ext[at + MB_ROD_STATE])
    for k in range(y.shape[0]):
        f1, f2, f3, _, _, _ = field_body(tau[k], y[k], ext, at)
        field_out[k, 0], field_out[k, 1], field_out[k, 2] = f1, f2, f3
        for r in range(int(ext[at + MB_RODS])):
            j = rods + r * N_ROD
            rod_h_out[k, r] = (ext[j] * f1 + ext[j + 1] * f2 + ext[j + 2] * f3) / MU0_H_M
            rod_b_out[k, r] = y[k, first + r] * ext[j + R_UNIT]


@njit(cache=True, nogil=True, error_model="numpy")
def trace_rod(h, b0, hc, bs, k, substeps):
    """B (T) along the path of fields h (N,) (A/m) from b0 (T), with the rod model (rod_db_dh).

    The model is rate independent (dB = dB/dH dH), so B follows from the path of H alone: each
    segment h[j] -> h[j+1] is integrated in H by classical RK4 with ``substeps`` equal steps, the
    direction (rising or not) that of the segment. Returns B at every h (N,).
    """
    n = h.shape[0]
    out = np.empty(n)
    out[0] = b0
    b = b0
    for j in range(n - 1):
        dh = (h[j + 1] - h[j]) / substeps
        rising = h[j + 1] >= h[j]
        hh = h[j]
        for _ in range(substeps):
            k1 = rod_db_dh(hh, rising, b, hc, bs, k)
            k2 = rod_db_dh(hh + 0.5 * dh, rising, b + 0.5 * dh * k1, hc, bs, k)
            k3 = rod_db_dh(hh + 0.5 * dh, rising, b + 0.5 * dh * k2, hc, bs, k)
            k4 = rod_db_dh(hh + dh, rising, b + dh * k3, hc, bs, k)
            b += dh * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
            hh += dh
        out[j + 1] = b
    return out

