"""Right-hand side of the planar pitch libration on an eccentric orbit and of its linearised motion (numba).

The equations and their derivation: core.eccentric.pitch (module docstring) and core.eccentric.linear. The
independent variable is the true anomaly nu, ' = d/dnu. State y = [alpha, alpha', X]: X rows x m columns of
the linearised state, stored row-major after the first two entries (rows 0: none; 2: pitch (d, d');
6: x = [u, v, d, u', v', d']; ROWS_NOMINAL: that state about alpha = 0 with the eccentric forcing).
core.integrators.loop integrates it as KIND_PITCH (parameters p = [Kz, e, Kx, Ky], ext = [rows], the
(6, 6) work matrix in place of the simulator's terms table).
"""

import math

from numba import njit

P_KZ, P_E, P_KX, P_KY = range(4)
"""Layout of p: the project's K parameters Kz, Kx, Ky (dimensionless) and the eccentricity e."""

ROWS_NOMINAL = 7
"""Mode of the linear state about the nominal attitude alpha = 0 of an eccentric orbit: y = [0, 0, x], x' =
A(nu; 0, 0) x + [0, 0, 0, 0, 0, 2 e sin nu / k] (the forcing of the pitch equation at alpha = 0)."""


@njit(cache=True, nogil=True, error_model="numpy")
def state_matrix_into(p, nu, alpha, alpha_p, a):
    """Write the 6x6 matrix A(nu) of x' = A x, x = [u, v, d, u', v', d'], about (alpha, alpha').

    p = [Kz, e, Kx, Ky]; see core.eccentric.pitch and core.eccentric.linear for the derivation.
    """
    kz, e, kx, ky = p[P_KZ], p[P_E], p[P_KX], p[P_KY]
    k = 1.0 + e * math.cos(nu)
    es2 = 2.0 * e * math.sin(nu) / k
    s, c = math.sin(alpha), math.cos(alpha)
    w = 1.0 + alpha_p
    for i in range(6):
        for j in range(6):
            a[i, j] = 0.0
    a[0, 3] = 1.0
    a[1, 4] = 1.0
    a[2, 5] = 1.0
    a[3, 0] = -(kx * k * w * w + 3.0 * kx * s * s) / k
    a[3, 1] = -3.0 * (kz + kx) * s * c / k
    a[3, 3] = es2
    a[3, 4] = (1.0 - kx) * w
    a[4, 0] = 3.0 * (kz - ky) * s * c / k
    a[4, 1] = -(ky * k * w * w + 3.0 * ky * c * c) / k
    a[4, 3] = -(1.0 - ky) * w
    a[4, 4] = es2
    a[5, 2] = -3.0 * kz * math.cos(2.0 * alpha) / k
    a[5, 5] = es2


@njit(cache=True, nogil=True, error_model="numpy")
def pitch_rhs(rows, p, nu, y, dy, a):
    """Write dy/dnu of y (module docstring) into dy; a is a (6, 6) work matrix (rows 6 and ROWS_NOMINAL)."""
    kz, e = p[P_KZ], p[P_E]
    k = 1.0 + e * math.cos(nu)
    es = e * math.sin(nu)
    al, ap = y[0], y[1]
    dy[0] = ap
    dy[1] = (2.0 * es * (ap + 1.0) - 1.5 * kz * math.sin(2.0 * al)) / k
    if rows == 0:
        return
    n = y.shape[0]
    if rows == 2:
        m = (n - 2) // 2
        j10 = -3.0 * kz * math.cos(2.0 * al) / k
        j11 = 2.0 * es / k
        for col in range(m):
            d, dp = y[2 + col], y[2 + m + col]
            dy[2 + col] = dp
            dy[2 + m + col] = j10 * d + j11 * dp
        return
    m = (n - 2) // 6
    if rows == ROWS_NOMINAL:  # about alpha = 0 with the eccentric forcing (core.eccentric.linear)
        dy[0] = 0.0
        dy[1] = 0.0
        al, ap = 0.0, 0.0
    state_matrix_into(p, nu, al, ap, a)
    for i in range(6):
        for col in range(m):
            acc = 0.0
            for j in range(6):
                if a[i, j] != 0.0:
                    acc += a[i, j] * y[2 + j * m + col]
            dy[2 + i * m + col] = acc
    if rows == ROWS_NOMINAL:
        dy[2 + 5 * m] += 2.0 * es / k
