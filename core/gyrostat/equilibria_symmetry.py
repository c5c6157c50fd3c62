"""The symmetries of a gyrostat's equilibrium equations, and closing a set of solutions under them.

With x = (c, o) and F the equations of core.gyrostat.equilibria (scaled moments m, wheel eps = h / (n max I)),

    F1..3 = o x (I o + eps) - 3 c x (I c),  F4 = c.c - 1,  F5 = o.o - 1,  F6 = c.o.

Sign flip of the radial axis. The gravity-gradient term is even in c, so (c, o) -> (-c, o) maps a
solution to a solution for every wheel: the attitude turned by pi about the orbit normal
(A -> A diag(-1, -1, 1), A = A_B/LVLH).

Body reflections. S = diag(s1, s2, s3), si = +-1, commutes with the diagonal I, and for any
orthogonal S, S (u x v) = det(S) (S u) x (S v). Hence

    F1..3(S c, S o; eps) = So x S (I o + S eps) - 3 Sc x S (I c) = det(S) S F1..3(c, o; S eps),

and the constraints are unchanged (|Sc| = |c|, Sc . So = c . o). So (c, o) -> (S c, S o) maps the
solutions for eps to those for S eps: a symmetry exactly when S eps = eps, i.e. si = -1 only on
axes where eps_i = 0. As attitudes: with det S = 1, S is a rotation by pi about a body principal
axis, A -> S A (e.g. about the wheel's axis when h is along it); with det S = -1, o x c changes sign
too and A -> (-S) A diag(-1, 1, -1): a turn by pi about the body axis where -S is +1, then by pi
about the along-track axis.

The group. The maps (c, o) -> (sc S c, S o), sc = +-1, S eps = eps, are 2 x 2^k distinct involutions
that commute, k the number of zero components of eps:
  * wheel along a principal axis (here z): 8 maps, S = diag(+-1, +-1, 1) with either sign of c;
  * wheel in a principal plane: 4; generic wheel: 2 (the sign of c only);
  * no wheel: 16 (all sign matrices; (c, o) -> (c, -o) is sc = -1, S = -E).
For a triaxial body the only orthogonal maps that preserve the inertia ellipsoid are these sign
matrices, so no other turn of the body (or reflection) is a symmetry of F.

The flips are exact in floating point, so an image of a computed solution has the same residual.
"""

from collections.abc import Iterator

import numpy as np

from core._types import FloatArray

SAME_TOL = 1e-7
"""Two solutions closer than this (max over the components of the unit vectors c, o, i.e. of the
direction cosines, dimensionless; relative to max |x_i| for the complex ones beyond 1) are the same.
Comparing c and o, not angles, makes the comparison modulo 2 pi and free of the Euler angles'
singularity: 1e-7 in a direction cosine is 1e-7 rad (2e-5 deg) in any angle."""

ACCURACY = 1e-15
"""Attainable accuracy of Newton's method on F in float64, per unit condition number: the residual
cannot go below ~4 round-offs of the O(1) terms, so a root with Jacobian condition number kappa is
known to about ACCURACY * kappa. Two solutions closer than SAME_TOL + ACCURACY * (kappa1 + kappa2)
cannot be told apart and count as one (near a bifurcation this merges the roots that are about to
coincide: they are then reported once, singular)."""


def symmetry_signs(eps: FloatArray) -> list[tuple[float, FloatArray]]:
    """The group of the module docstring: (sc, s) pairs, x -> (sc s c, s o); the identity first."""
    e = np.asarray(eps, dtype=float)
    free = [i for i in range(3) if e[i] == 0.0]
    out = []
    for sc in (1.0, -1.0):
        for k in range(2 ** len(free)):
            s = np.ones(3)
            for bit, i in enumerate(free):
                if k >> bit & 1:
                    s[i] = -1.0
            out.append((sc, s))
    return out


def images(x: np.ndarray, eps: FloatArray) -> Iterator[np.ndarray]:
    """Every image of x = (c, o) under the group (x itself first)."""
    for sc, s in symmetry_signs(eps):
        yield np.concatenate([sc * s * x[0:3], s * x[3:6]])


KAPPA_CAP = 1e12
"""Condition numbers are capped here in merge_radius (so the radius stays below 2e-3): at an exactly
singular root kappa is ~1e16 or inf, and merging everything within ACCURACY * kappa ~ 10 would merge
distinct equilibria. Beyond 1e12 a partner root is within ~1e-6 (pitchfork: ~sqrt(1 / kappa))."""


def merge_radius(kappa_a: float, kappa_b: float) -> float:
    """Distance below which two solutions of condition numbers kappa_a, kappa_b are one (ACCURACY)."""
    return SAME_TOL + ACCURACY * (min(kappa_a, KAPPA_CAP) + min(kappa_b, KAPPA_CAP))


class SolutionSet:
    """Distinct solutions (real or complex), each with the condition number of F's Jacobian there."""

    def __init__(self) -> None:
        self.points: list[np.ndarray] = []
        self.kappas: list[float] = []
        self.by_symmetry: list[bool] = []
        self.hits: list[int] = []

    def index(self, x: np.ndarray, kappa: float) -> int:
        """Index of the solution x is the same as, or -1."""
        size = max(1.0, float(np.max(np.abs(x))))  # relative for the large complex solutions
        for i, (y, k) in enumerate(zip(self.points, self.kappas, strict=True)):
            if np.max(np.abs(x - y)) <= merge_radius(kappa, k) * size:
                return i
        return -1

    def add(self, x: np.ndarray, kappa: float, by_symmetry: bool = False) -> bool:
        """Add x unless it is already there (then count a hit); True if it was new."""
        i = self.index(x, kappa)
        if i >= 0:
            if not by_symmetry:
                self.hits[i] += 1
            return False
        self.points.append(x)
        self.kappas.append(kappa)
        self.by_symmetry.append(by_symmetry)
        self.hits.append(0 if by_symmetry else 1)
        return True

    def close(self, eps: FloatArray, conjugate: bool = False) -> int:
        """Add every image under the group (and the complex conjugates); returns how many were added.

        The conjugate of a solution is one because F has real coefficients."""
        added = 0
        for x, k in list(zip(self.points, self.kappas, strict=True)):
            for y in images(x, eps):
                added += self.add(y, k, by_symmetry=True)
                if conjugate:
                    added += self.add(np.conj(y), k, by_symmetry=True)
        return added

    def __len__(self) -> int:
        return len(self.points)
