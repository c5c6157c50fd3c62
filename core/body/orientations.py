"""Which way to fly a body: every proper assignment of its principal axes to the LVLH axes.

A principal-axis triad can be put on the body (LVLH-aligned) axes x (radial), y (along-track),
z (orbit normal) in 24 proper ways: 6 permutations (which principal axis goes where) times 4
sign patterns with determinant +1. Flipping the sign of two axes is a half-turn of the body
about the third; the moments about the LVLH axes, hence K, the verdict and the frequencies,
do not change. So the 24 assignments fall into 6 groups of 4, one per permutation, and each
group is classified once (core.stability.classification.classify, core.linear.rigid_body.natural_modes,
core.stability.k_plane.k_plane_margins) and ranked best first.

Principal axes are numbered 1, 2, 3 in the order of core.body.inertia.inertia_from_input: the
order given for principal moments, or for a tensor the principal axis nearest to each given
axis.
"""

from dataclasses import dataclass
from itertools import permutations, product

import numpy as np
import numpy.typing as npt

from core._types import FloatArray
from core._validate import positive_float
from core.body.inertia import PrincipalInertia, inertia_from_input, k_parameters
from core.errors import OrbitNotPhysicalError
from core.linear.rigid_body import natural_modes
from core.stability.classification import BOUNDARY_TOL, VERDICTS, StabilityResult, classify
from core.stability.k_plane import KPlaneMargins, k_plane_margins

LVLH_AXES = ("x", "y", "z")
LVLH_AXIS_ROLES = {"x": "radial (zenith)", "y": "along-track", "z": "orbit normal"}


def proper_assignments() -> list[tuple[tuple[int, ...], list[FloatArray]]]:
    """All 24 signed permutation matrices with det +1, grouped by permutation.

    Returns a list of (permutation, [4 matrices]); P[i, perm[i]] = sign_i, so body axis i
    is principal axis perm[i] (times sign_i), i.e. v_body = P v_principal.
    """
    out = []
    for perm in permutations(range(3)):
        base = np.zeros((3, 3))
        base[np.arange(3), perm] = 1.0
        parity = np.linalg.det(base)
        group = []
        for signs in product((1.0, -1.0), repeat=3):
            if np.prod(signs) == parity:  # det(diag(signs) base) = prod(signs) * parity = +1
                group.append(np.diag(signs) @ base)
        out.append((perm, group))
    return out


@dataclass(frozen=True)
class AxisAssignment:
    """One proper assignment of principal axes to body (LVLH-aligned) axes.

    Attributes
    ----------
    permutation : (3,) tuple  body axis x, y, z carries principal axis permutation[i] (0-based).
    signs : (3,) tuple  +-1: body axis i = signs[i] * principal axis permutation[i].
    dcm_body_from_principal : (3, 3)  v_body = A v_principal (a signed permutation, det +1).
    dcm_body_from_given : (3, 3)  v_body = A v_given for the frame the tensor was given in
        (= dcm_body_from_principal @ PrincipalInertia.dcm_body_from_given).
    label : str  e.g. 'x=+1 y=-3 z=+2' (principal axes numbered from 1).
    """

    permutation: tuple
    signs: tuple
    dcm_body_from_principal: np.ndarray
    dcm_body_from_given: np.ndarray
    label: str


@dataclass(frozen=True)
class OrientationOption:
    """One permutation of the principal axes with its 4 sign variants (same physics).

    Attributes
    ----------
    rank : int  1 = best.
    permutation : (3,) tuple  principal axis (0-based) on body x, y, z.
    moments_kg_m2 : (3,)  the resulting [Ix, Iy, Iz] about body x, y, z (kg m^2).
    k : (Kx, Ky, Kz)
    stability : core.stability.classification.StabilityResult
    modes : list of core.linear.rigid_body.Mode  pitch, roll_yaw_fast, roll_yaw_slow.
    margins : core.stability.k_plane.KPlaneMargins  distances to the boundaries in the Kx-Ky plane.
    assignments : tuple of 4 AxisAssignment  the sign variants.
    """

    rank: int
    permutation: tuple
    moments_kg_m2: np.ndarray
    k: tuple
    stability: StabilityResult
    modes: list
    margins: KPlaneMargins
    assignments: tuple

    @property
    def verdict(self) -> str:
        return self.stability.verdict


@dataclass(frozen=True)
class Orientations:
    """The 6 options (24 assignments), best first.

    Attributes
    ----------
    principal : core.body.inertia.PrincipalInertia  the moments and axes the assignments refer to.
    mean_motion_rad_s : float
    options : tuple of 6 OrientationOption, best first: stable before neutral before
        unstable; stable by decreasing distance to the nearest boundary; unstable by
        increasing fastest growth rate; ties by permutation.
    """

    principal: PrincipalInertia
    mean_motion_rad_s: float
    options: tuple

    @property
    def assignments(self) -> list[tuple[int, AxisAssignment]]:
        """All 24 (rank, AxisAssignment) pairs, best option first."""
        return [(o.rank, a) for o in self.options for a in o.assignments]

    @property
    def best(self) -> OrientationOption:
        return self.options[0]


def _label(perm, signs):
    return " ".join(f"{ax}={'+' if s > 0 else '-'}{p + 1}" for ax, p, s in zip(LVLH_AXES, perm, signs, strict=True))


def _sort_key(option):
    code = VERDICTS.index(option.stability.verdict)
    if option.stability.verdict == "stable":
        score = -option.margins.distance
    else:
        score = max(m.growth_rate_1_s for m in option.modes)
    return (code, score, option.permutation)


def orientations(inertia: npt.ArrayLike, mean_motion_rad_s: float, tol: float = BOUNDARY_TOL) -> Orientations:
    """Classify every proper assignment of principal axes to LVLH axes, best first.

    Parameters
    ----------
    inertia : (3,) principal moments or (3, 3) tensor (kg m^2).
    mean_motion_rad_s : float  orbit mean motion n (rad/s).
    tol : float  boundary half-width of core.stability.classification.

    Returns
    -------
    Orientations
    """
    pi = inertia_from_input(inertia)
    n = positive_float(mean_motion_rad_s, "mean_motion_rad_s", OrbitNotPhysicalError)
    moments_p = pi.moments_kg_m2
    options = []
    for perm, group in proper_assignments():
        m = moments_p[list(perm)]
        kx, ky, kz = (float(v) for v in k_parameters(*m))
        assignments = tuple(
            AxisAssignment(
                permutation=tuple(int(p) for p in perm),
                signs=tuple(float(p[i, perm[i]]) for i in range(3)),
                dcm_body_from_principal=p,
                dcm_body_from_given=p @ pi.dcm_body_from_given,
                label=_label(perm, [p[i, perm[i]] for i in range(3)]),
            )
            for p in group
        )
        options.append(OrientationOption(
            rank=0, permutation=tuple(int(p) for p in perm), moments_kg_m2=m, k=(kx, ky, kz),
            stability=classify(kx, ky, kz, tol=tol), modes=natural_modes(kx, ky, kz, n),
            margins=k_plane_margins(kx, ky, kz, tol=tol), assignments=assignments,
        ))
    options.sort(key=_sort_key)
    ranked = tuple(
        OrientationOption(rank=i + 1, **{f: getattr(o, f) for f in
                                         ("permutation", "moments_kg_m2", "k", "stability", "modes", "margins",
                                          "assignments")})
        for i, o in enumerate(options)
    )
    return Orientations(principal=pi, mean_motion_rad_s=n, options=ranked)
