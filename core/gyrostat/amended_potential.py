"""The amended potential of a gyrostat in LVLH: which equilibria are Lyapunov stable by energy.

On a circular orbit the Jacobi integral (energy in the rotating frame) of a body with a wheel of
constant momentum h (body axes) is E = 1/2 w_r . I w_r + U(A), with w_r the rate relative to LVLH
and the amended potential (J)

    U = 3/2 n^2 c . I c - 1/2 n^2 o . I o - n h . o,

c = A e1 (radial) and o = A e3 (orbit normal) in body axes. (The Lagrangian in the rotating frame
is 1/2 w . I w + h . w - 3/2 n^2 c . I c with w = w_r + n o; U is the potential part minus the
terms of zeroth order in w_r.) Its stationary points are the relative equilibria: with
A = (E - [phi x]) A*, dU = phi . (n^2 o x I o + n o x h - 3 n^2 c x I c).

Stability, three kinds:
  * a strict minimum of U (Hessian positive definite): E is a Lyapunov function, so the
    equilibrium is Lyapunov stable for the nonlinear motion (Lagrange-Dirichlet, with Routh's
    amended potential), and a damper makes it asymptotically stable. The published count "4 of the
    24 rigid-body equilibria are stable" (the Lagrange attitudes: largest axis on the orbit normal,
    smallest radial) counts these.
  * not a minimum but every eigenvalue of the linearisation on the imaginary axis: gyroscopic
    stability. It holds only for the linear model without dissipation; energy does not bound the
    nonlinear motion, and by the Kelvin-Tait-Chetaev theorem any damping that acts on every mode
    destroys it (the DeBra-Delp attitudes of a rigid body, region 2 of the stability diagram).
  * unstable: an eigenvalue with Re > 0 (an odd number of negative eigenvalues of the Hessian
    always gives one: det of the stiffness < 0).

Hessian. With c(phi) = c* + [c* x] phi + 1/2 [phi x]^2 c* + O(phi^3) (the same for o), the second
order of 1/2 v . Q v is 1/2 phi^T H_Q(v) phi and that of p . o is 1/2 phi^T H_p(o) phi with

    H_Q(v) = -[v x] Q [v x] + sym(v (Q v)^T) - (v . Q v) E,     H_p(o) = sym(o p^T) - (p . o) E,

so H = 3 n^2 H_I(c) - n^2 H_I(o) - n H_h(o) (N m = J / rad^2). At an equilibrium it is the stiffness
of core.gyrostat.equilibria.linear_state_matrix_at (the tests check it).
"""

import numpy as np

from core._types import FloatArray, Vector
from core.gyrostat.model import cross_matrix

POTENTIAL_TOL = 1e-9
"""The Hessian is positive definite if its smallest eigenvalue exceeds POTENTIAL_TOL n^2 max I: the
same relative margin as core.gyrostat.model.EIGEN_TOL for eigenvalues (the Hessian's eigenvalues are
squared frequencies times inertias; 1e-9 of n^2 max I is far below any designed stiffness and above
the round-off of the 3x3 eigenvalue problem, ~1e-16)."""

STABILITY_KINDS = ("potential_minimum", "gyroscopic", "neutral", "unstable")


def amended_potential(moments: Vector, n_rad_s: float, wheel: Vector, dcm_body_from_lvlh: FloatArray) -> float:
    """U of the module docstring (J); moments (kg m^2), n (rad/s), wheel (N m s, body axes), A_B/LVLH."""
    i = np.asarray(moments, dtype=float)
    a = np.asarray(dcm_body_from_lvlh, dtype=float)
    c, o = a[:, 0], a[:, 2]
    n = float(n_rad_s)
    return float(1.5 * n * n * c @ (i * c) - 0.5 * n * n * o @ (i * o) - n * np.asarray(wheel, dtype=float) @ o)


def _sym(m: np.ndarray) -> np.ndarray:
    return 0.5 * (m + m.T)


def potential_hessian(moments: Vector, n_rad_s: float, wheel: Vector, dcm_body_from_lvlh: FloatArray) -> FloatArray:
    """d^2 U / d phi^2 (3, 3) (N m), A = (E - [phi x]) A*; symmetric. Meaningful at an equilibrium."""
    i = np.asarray(moments, dtype=float)
    a = np.asarray(dcm_body_from_lvlh, dtype=float)
    c, o = a[:, 0], a[:, 2]
    n = float(n_rad_s)
    h = np.asarray(wheel, dtype=float)
    e = np.eye(3)

    def quadratic(v: np.ndarray) -> np.ndarray:
        x = cross_matrix(v)
        return -x @ np.diag(i) @ x + _sym(np.outer(v, i * v)) - float(v @ (i * v)) * e

    linear = _sym(np.outer(o, h)) - float(h @ o) * e
    return _sym(3.0 * n * n * quadratic(c) - n * n * quadratic(o) - n * linear)


def stability_kind(verdict: str, hessian: FloatArray, n_rad_s: float, max_moment: float) -> str:
    """'potential_minimum' | 'gyroscopic' | 'neutral' | 'unstable' (module docstring).

    verdict is the linear verdict (core.gyrostat.model.verdict_from_eigenvalues): 'unstable' stays
    unstable; otherwise a positive definite Hessian (POTENTIAL_TOL) is a potential minimum, and a
    linearly stable one that is not is gyroscopic; 'neutral' (a zero or repeated root on the axis,
    e.g. at a bifurcation) with no strict minimum is left neutral: neither test decides."""
    if verdict == "unstable":
        return "unstable"
    lowest = float(np.min(np.linalg.eigvalsh(np.asarray(hessian, dtype=float))))
    if lowest > POTENTIAL_TOL * float(n_rad_s) ** 2 * float(max_moment):
        return "potential_minimum"
    return "gyroscopic" if verdict == "stable" else "neutral"
