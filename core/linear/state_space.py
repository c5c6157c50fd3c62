"""One linear time-invariant system: x' = A x + B u, y = C x + D u, with named states, inputs and outputs.

Modelled on python-control's ``StateSpace`` (``control.ss``: A, B, C, D, ``state_labels``, ``input_labels``,
``output_labels``, ``frequency_response``, ``poles``), without depending on it. Every linear model of the
service is one of these or carries one: the rigid body (core.linear.rigid_body.LinearModel), the gyrostat
(core.gyrostat.linear.GyrostatLinearModel), the eccentric model's samples of A(nu)
(core.eccentric.linear.EccentricLinearModel), the pointing budget's plant (core.pointing.budget.LinearPlant) and each
relative equilibrium of the gyrostat (core.gyrostat.equilibria.Equilibrium.system).

Units are the model's: for the attitude models x = [alpha, alpha'] (rad, rad/s; plus a damper's states),
u a body torque (N m), y the three angles (rad), A in 1/s and 1/s^2 blocks, omega in rad/s.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core._types import ComplexArray, FloatArray
from core.errors import InputError


def eigenvalue_order(values: list[complex]) -> list[complex]:
    """Sort by real part, then imaginary part, each rounded to 14 decimals (sign noise on zeros); -0.0 becomes 0.0.

    The keys are numpy.round's, rint(x 1e14) / 1e14, in Python floats: these are a handful of roots, for which
    numpy's per-call cost was most of the time (tests/core/test_linear.py checks the order against numpy's).
    """
    zs = [complex(z) + 0j for z in values]  # + 0j turns -0.0 into 0.0
    try:  # numpy.round(x, 14) is rint(x * 1e14) / 1e14; round() rounds half to even, as rint
        keys = [(round(z.real * 1e14) / 1e14, round(z.imag * 1e14) / 1e14) for z in zs]
    except (ValueError, OverflowError):  # NaN, inf, or x 1e14 overflowing: numpy's keys (inf, nan)
        v = np.array(zs, dtype=complex)
        with np.errstate(over="ignore", invalid="ignore"):
            order = np.lexsort((np.round(v.imag, 14), np.round(v.real, 14))).tolist()
        return [zs[i] for i in order]
    return [zs[i] for i in sorted(range(len(zs)), key=keys.__getitem__)]  # stable, as lexsort


def sort_eigenvalues(values: npt.ArrayLike) -> ComplexArray:
    """eigenvalue_order of any array-like of eigenvalues, as a complex array."""
    items = values if isinstance(values, list) else np.asarray(values, dtype=complex).ravel().tolist()
    return np.array(eigenvalue_order(items), dtype=complex)


def _names(given: Sequence[str] | None, count: int, prefix: str, what: str) -> tuple[str, ...]:
    """The given names (one per row or column), or python-control's defaults x[0], u[0], y[0], ..."""
    if given is None:
        return tuple(f"{prefix}[{i}]" for i in range(count))
    names = tuple(str(v) for v in given)
    if len(names) != count:
        raise InputError(f"{what}: expected {count} names, one per {prefix}, found {len(names)}")
    return names


@dataclass(frozen=True, eq=False)
class StateSpace:
    """x' = A x + B u, y = C x + D u.

    Attributes
    ----------
    A : (n, n) float  State matrix.
    B : (n, m) float  Input matrix (input to state derivative).
    C : (p, n) float  Output matrix.
    D : (p, m) float  Feedthrough (zeros for every attitude model here).
    state_names, input_names, output_names : tuple of str  One per state, input, output.

    Build it with :func:`state_space` (which checks shapes and fills D and the names); the arrays are
    stored as given (not copied), so the matrix a model was built from is the one it reports.
    """

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    @property
    def nstates(self) -> int:
        return int(self.A.shape[0])

    @property
    def ninputs(self) -> int:
        return int(self.B.shape[1])

    @property
    def noutputs(self) -> int:
        return int(self.C.shape[0])

    def eigenvalues(self) -> ComplexArray:
        """Eigenvalues of A (rad/s for the attitude models), sorted as :func:`sort_eigenvalues`
        (python-control's ``poles``)."""
        return sort_eigenvalues(np.linalg.eigvals(self.A))

    def resolvent_system(self, omega_rad_s: float, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(i omega E - A, B u): the linear system whose solution X is the steady state of the input
        Re[u e^{i omega t}] (u a complex phasor). At omega = 0 it is (-A, B u), real for a real u."""
        a = self.A
        lhs = 1j * omega_rad_s * np.eye(a.shape[0]) - a if omega_rad_s else -a
        return lhs, self.B @ u

    def steady_state(self, omega_rad_s: float, u: np.ndarray) -> np.ndarray:
        """State phasor X = (i omega E - A)^-1 B u of the steady response to Re[u e^{i omega t}].

        Raises numpy.linalg.LinAlgError where i omega is an eigenvalue of A (exactly singular); see
        :meth:`least_squares_steady_state`.
        """
        return np.linalg.solve(*self.resolvent_system(omega_rad_s, u))

    def least_squares_steady_state(self, omega_rad_s: float, u: np.ndarray) -> np.ndarray:
        """The least-squares X of (i omega E - A) X = B u: where the resolvent is singular, a mode at i omega that
        the input does not force is left at zero."""
        return np.linalg.lstsq(*self.resolvent_system(omega_rad_s, u), rcond=None)[0]

    def output(self, x: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        """y = C x + D u (D u only where D has a non-zero entry: an exact zero adds nothing, not even -0.0 + 0.0)."""
        y = self.C @ x
        if u is not None and np.any(self.D):
            y = y + self.D @ u
        return y

    def frequency_response(self, omega_rad_s: npt.ArrayLike) -> ComplexArray:
        """G(i omega) = C (i omega E - A)^-1 B + D at each frequency (rad/s): shape (len(omega), p, m).

        Raises numpy.linalg.LinAlgError where i omega is an eigenvalue of A.
        """
        w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
        out = np.empty((w.size, self.noutputs, self.ninputs), dtype=complex)
        e = np.eye(self.nstates)
        for i, wi in enumerate(w):
            out[i] = self.C @ np.linalg.solve(1j * wi * e - self.A, self.B) + self.D
        return out


def state_space(a: npt.ArrayLike, b: npt.ArrayLike | None = None, c: npt.ArrayLike | None = None,
                d: npt.ArrayLike | None = None, state_names: Sequence[str] | None = None,
                input_names: Sequence[str] | None = None, output_names: Sequence[str] | None = None) -> StateSpace:
    """A StateSpace with its shapes checked.

    Parameters
    ----------
    a : (n, n)  State matrix.
    b : (n, m) or None  Input matrix; None: no inputs (m = 0).
    c : (p, n) or None  Output matrix; None: every state is an output (C = E).
    d : (p, m) or None  Feedthrough; None: zeros.
    state_names, input_names, output_names : names, one per state, input, output; None: x[i], u[i], y[i]
        (outputs default to the state names when C = E).
    """
    a = np.asarray(a, dtype=float)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise InputError(f"A must be a square matrix: expected shape (n, n), found {a.shape}")
    n = a.shape[0]
    b = np.zeros((n, 0)) if b is None else np.asarray(b, dtype=float)
    if b.ndim != 2 or b.shape[0] != n:
        raise InputError(f"B must have one row per state: expected shape ({n}, m), found {b.shape}")
    identity_output = c is None
    c = np.eye(n) if c is None else np.asarray(c, dtype=float)
    if c.ndim != 2 or c.shape[1] != n:
        raise InputError(f"C must have one column per state: expected shape (p, {n}), found {c.shape}")
    p, m = c.shape[0], b.shape[1]
    d = np.zeros((p, m)) if d is None else np.asarray(d, dtype=float)
    if d.shape != (p, m):
        raise InputError(f"D maps the inputs to the outputs: expected shape ({p}, {m}), found {d.shape}")
    states = _names(state_names, n, "x", "state_names")
    if output_names is None and identity_output and state_names is not None:
        output_names = states
    return StateSpace(a, b, c, d, states, _names(input_names, m, "u", "input_names"),
                      _names(output_names, p, "y", "output_names"))


TORQUE_INPUTS = ("torque_x", "torque_y", "torque_z")
"""Inputs of the attitude models: the body torque (N m) about body x, y, z."""
ANGLE_OUTPUTS = ("alpha_x", "alpha_y", "alpha_z")
"""Outputs of the attitude models: the 1-2-3 angles (rad)."""


def torque_input_matrix(moments: npt.ArrayLike, count: int = 6) -> FloatArray:
    """B of x' = A x + B u for a body torque u (N m), x = [alpha, alpha'] and, for count 9, a sphere's rate
    s = omega_d - omega relative to the body (core.gyrostat).

    To first order omega' = alpha'' about LVLH, so I alpha'' = ... + u: alpha'' gets I^-1 u; s' has -omega',
    so the sphere's states get -I^-1 u.
    """
    b = np.zeros((count, 3))
    b[3:6] = np.diag(1.0 / np.asarray(moments, dtype=float))
    if count == 9:
        b[6:9] = -b[3:6]
    return b


def attitude_system(a: npt.ArrayLike, moments: npt.ArrayLike, state_names: Sequence[str]) -> StateSpace:
    """The attitude model with state matrix a as a StateSpace: the body torque in (N m, torque_input_matrix),
    the three angles out (C picks the first three states, rad), no feedthrough."""
    a = np.asarray(a, dtype=float)
    c = np.zeros((3, a.shape[0]))
    c[:, :3] = np.eye(3)
    return state_space(a, torque_input_matrix(moments, a.shape[0]), c, None, state_names, TORQUE_INPUTS,
                       ANGLE_OUTPUTS)
