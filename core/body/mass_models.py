"""Mass models: a body built from parts gives its inertia tensor about the centre of mass.

Parts are point masses and uniform solids (box, solid cylinder, thin rod), each with a mass,
its size, the position of its own centre of mass and its orientation, all in one set of
*structure axes* S (the axes the designer draws in; at the nominal attitude they are
aligned with LVLH: x radial, y along-track, z orbit normal). A part's orientation is the
matrix A_P/S mapping structure components to part components (like A_B/LVLH), given as a
matrix or as 1-2-3 angles: A_P/S = A_123(alpha).

About its own centre, in its own axes, a part has the textbook tensor:
  box a x b x c (along part x, y, z): m/12 diag(b^2 + c^2, a^2 + c^2, a^2 + b^2);
  solid cylinder, radius r, length h along part z: diag(m(3r^2 + h^2)/12, same, m r^2/2);
  thin rod, length L along part z: diag(m L^2/12, m L^2/12, 0); point mass: 0.
In structure axes it is A^T J_P A, and about the body's centre of mass c (parallel-axis
theorem) it gains m (|d|^2 E - d d^T), d = part position - c.

:func:`boom_length_for_target` answers the classic design question for a bus (box) + boom
(rod) + tip mass: how long a boom gives a target pitch period or stability margin.
"""

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

from core._types import FloatArray
from core._validate import finite_array, finite_float, positive_float
from core.attitude.frames import a_123, check_rotation_matrix
from core.body.inertia import PrincipalInertia, k_parameters, principal_axes, principal_moments
from core.errors import AttitudeError, InertiaNotPhysicalError, MassModelError, MassModelPartsError
from core.stability.k_plane import k_plane_margins

KINDS = ("point", "box", "cylinder", "rod")

DEGENERATE_RTOL = 1e-12
"""A principal moment below DEGENERATE_RTOL times the largest is rounding noise of a zero
moment (point masses on a line: a 1e-16 relative residue is typical); no principal frame is
given then, since K parameters would divide by it."""


@dataclass(frozen=True)
class Part:
    """One part of a mass model (construct with point_mass, box, cylinder, rod or part_from_spec).

    Attributes
    ----------
    kind : str  one of KINDS.
    mass_kg : float
    position_m : (3,)  the part's centre of mass in structure axes (m).
    dcm_part_from_structure : (3, 3)  A_P/S, maps structure components to part components.
    inertia_own_kg_m2 : (3, 3)  about the part's centre, in part axes (kg m^2).
    dimensions_m : dict  the sizes it was built from (m).
    name : str
    """

    kind: str
    mass_kg: float
    position_m: np.ndarray
    dcm_part_from_structure: np.ndarray
    inertia_own_kg_m2: np.ndarray
    dimensions_m: dict = field(default_factory=dict)
    name: str = ""

    @property
    def inertia_structure_kg_m2(self) -> FloatArray:
        """Tensor about the part's own centre in structure axes: A^T J_P A (kg m^2)."""
        a = self.dcm_part_from_structure
        return a.T @ self.inertia_own_kg_m2 @ a


def _what(kind, name):
    return f"{kind} {name!r}" if name else kind


def _orientation(angles_123_rad, dcm_part_from_structure, what):
    if angles_123_rad is not None and dcm_part_from_structure is not None:
        raise MassModelError(f"{what}: give the orientation as angles_123_rad or as dcm_part_from_structure, not both")
    if dcm_part_from_structure is not None:
        try:
            return check_rotation_matrix(dcm_part_from_structure, name=f"{what} dcm_part_from_structure")
        except AttitudeError as e:
            raise MassModelError(str(e)) from None
    if angles_123_rad is not None:
        return a_123(finite_array(angles_123_rad, f"{what} angles_123_rad", shape=(3,), error=MassModelError))
    return np.eye(3)


def _common(kind, mass_kg, position_m, angles_123_rad, dcm_part_from_structure, name):
    what = _what(kind, name)
    m = positive_float(mass_kg, f"{what} mass_kg", MassModelError)
    p = finite_array(position_m, f"{what} position_m", shape=(3,), error=MassModelError)
    return what, m, p, _orientation(angles_123_rad, dcm_part_from_structure, what)


def point_mass(mass_kg: float, position_m: npt.ArrayLike, name: str = "") -> Part:
    """A point mass (kg) at position_m (m, structure axes)."""
    _, m, p, a = _common("point", mass_kg, position_m, None, None, name)
    return Part("point", m, p, a, np.zeros((3, 3)), {}, name)


def box(mass_kg: float, size_m: npt.ArrayLike, position_m: npt.ArrayLike = (0.0, 0.0, 0.0), *,
        angles_123_rad: npt.ArrayLike | None = None, dcm_part_from_structure: npt.ArrayLike | None = None,
        name: str = "") -> Part:
    """A uniform box: size_m = (a, b, c) edges along part x, y, z (m); position = its centre."""
    what, m, p, a = _common("box", mass_kg, position_m, angles_123_rad, dcm_part_from_structure, name)
    size = finite_array(size_m, f"{what} size_m", shape=(3,), error=MassModelError)
    if np.any(size < 0):
        raise MassModelError(f"{what} size_m must be >= 0 in each direction, found {size.tolist()}")
    sa, sb, sc = size**2
    j = m / 12.0 * np.diag([sb + sc, sa + sc, sa + sb])
    return Part("box", m, p, a, j, {"size_m": tuple(float(v) for v in size)}, name)


def cylinder(mass_kg: float, radius_m: float, length_m: float, position_m: npt.ArrayLike = (0.0, 0.0, 0.0), *,
             angles_123_rad: npt.ArrayLike | None = None, dcm_part_from_structure: npt.ArrayLike | None = None,
             name: str = "") -> Part:
    """A uniform solid cylinder, axis along part z: radius (m), length (m); position = its centre."""
    what, m, p, a = _common("cylinder", mass_kg, position_m, angles_123_rad, dcm_part_from_structure, name)
    r = positive_float(radius_m, f"{what} radius_m", MassModelError)
    h = finite_float(length_m, f"{what} length_m", MassModelError)
    if h < 0:
        raise MassModelError(f"{what} length_m must be >= 0, found {h:g}")
    t = m * (3.0 * r * r + h * h) / 12.0
    j = np.diag([t, t, 0.5 * m * r * r])
    return Part("cylinder", m, p, a, j, {"radius_m": r, "length_m": h}, name)


def rod(mass_kg: float, length_m: float, position_m: npt.ArrayLike = (0.0, 0.0, 0.0), *,
        angles_123_rad: npt.ArrayLike | None = None, dcm_part_from_structure: npt.ArrayLike | None = None,
        name: str = "") -> Part:
    """A uniform thin rod along part z, length (m); position = its centre. No inertia about its axis."""
    what, m, p, a = _common("rod", mass_kg, position_m, angles_123_rad, dcm_part_from_structure, name)
    length = finite_float(length_m, f"{what} length_m", MassModelError)
    if length < 0:
        raise MassModelError(f"{what} length_m must be >= 0, found {length:g}")
    t = m * length * length / 12.0
    return Part("rod", m, p, a, np.diag([t, t, 0.0]), {"length_m": length}, name)


_SPEC_KEYS = {
    "point": {"mass_kg", "position_m"},
    "box": {"mass_kg", "size_m", "position_m", "angles_123_rad", "dcm_part_from_structure"},
    "cylinder": {"mass_kg", "radius_m", "length_m", "position_m", "angles_123_rad", "dcm_part_from_structure"},
    "rod": {"mass_kg", "length_m", "position_m", "angles_123_rad", "dcm_part_from_structure"},
}
_BUILDERS: dict[str, Callable[..., Part]] = {"point": point_mass, "box": box, "cylinder": cylinder, "rod": rod}


def part_from_spec(spec: Mapping[str, Any]) -> Part:
    """Build a Part from a plain dict: {"kind": "box", "mass_kg": ..., "size_m": [...], ...}.

    Keys per kind: point (mass_kg, position_m); box (mass_kg, size_m, position_m,
    angles_123_rad | dcm_part_from_structure); cylinder (mass_kg, radius_m, length_m,
    position_m, orientation); rod (mass_kg, length_m, position_m, orientation); all may
    carry "name".
    """
    if not isinstance(spec, dict):
        raise MassModelError(f"a part must be a mapping with a 'kind', found {type(spec).__name__}")
    kind = spec.get("kind")
    if kind not in KINDS:
        raise MassModelError(f"part kind must be one of {', '.join(KINDS)}; found {kind!r}")
    args = {k: v for k, v in spec.items() if k not in ("kind", "name")}
    unknown = set(args) - _SPEC_KEYS[kind]
    if unknown:
        raise MassModelError(
            f"{kind} part: unknown keys {sorted(unknown)}; expected some of {sorted(_SPEC_KEYS[kind])}")
    try:
        return _BUILDERS[kind](**args, name=str(spec.get("name", "")))
    except TypeError as e:
        raise MassModelError(f"{kind} part: {e}") from None


@dataclass(frozen=True)
class MassProperties:
    """Mass properties of a parts model.

    Attributes
    ----------
    total_mass_kg : float
    center_of_mass_m : (3,)  in structure axes (m).
    inertia_tensor_kg_m2 : (3, 3)  about the centre of mass, structure axes (kg m^2).
    principal : core.body.inertia.PrincipalInertia or None  principal moments and axes
        (dcm_body_from_given maps structure to principal components); None when the tensor
        is not that of a rigid body with positive moments (e.g. a two-point dumbbell, whose
        moment about its axis is 0), with the reason in ``principal_note``.
    principal_note : str or None
    parts : tuple of Part
    """

    total_mass_kg: float
    center_of_mass_m: np.ndarray
    inertia_tensor_kg_m2: np.ndarray
    principal: PrincipalInertia | None
    principal_note: str | None
    parts: tuple


def mass_properties(parts: Sequence[Part]) -> MassProperties:
    """Total mass, centre of mass and inertia tensor about it of a list of parts.

    J = sum over parts of [A^T J_P A + m (|d|^2 E - d d^T)], d = position - centre of mass.

    Parameters
    ----------
    parts : sequence of Part (or of dicts for part_from_spec).

    Returns
    -------
    MassProperties
    """
    parts = tuple(p if isinstance(p, Part) else part_from_spec(p) for p in parts)
    if not parts:
        raise MassModelError("a mass model needs at least one part, found none")
    m = np.array([p.mass_kg for p in parts])
    pos = np.array([p.position_m for p in parts])
    total = float(m.sum())
    com = (m[:, None] * pos).sum(axis=0) / total
    d = pos - com
    j = sum(p.inertia_structure_kg_m2 for p in parts)
    shift = np.sum(d * d, axis=1)[:, None, None] * np.eye(3) - d[:, :, None] * d[:, None, :]
    j = j + np.sum(m[:, None, None] * shift, axis=0)
    j = 0.5 * (j + j.T)
    w = np.linalg.eigvalsh(j)
    if w[-1] > 0 and w[0] <= DEGENERATE_RTOL * w[-1]:
        principal = None
        note = (f"mass model inertia_kg_m2 must be positive definite: expected all principal moments > "
                f"{DEGENERATE_RTOL:g} x the largest, found {w.tolist()} (a moment of 0: the masses lie on a line)")
    else:
        try:
            principal, note = principal_axes(j, name="mass model inertia_kg_m2"), None
        except InertiaNotPhysicalError as e:
            principal, note = None, str(e)
    return MassProperties(total, com, j, principal, note, parts)


def resolve_mass_model(specs: Sequence[Mapping[str, Any]], rigid_body: bool = True) -> MassProperties:
    """The mass properties of a body given as parts in plain data (part_from_spec's dicts, SI units).

    Every part is built and checked, and every refused one's reason is collected: MassModelPartsError
    lists (index, kind, message) for each, so a caller can name them all at once. With rigid_body, parts
    that make no rigid body (a moment of 0: point masses on a line) are refused too, with
    MassProperties.principal_note as the MassModelError's message; without, such properties are returned
    (principal None), as /v1/mass-properties reports them.
    """
    parts, problems = [], []
    for i, spec in enumerate(specs):
        try:
            parts.append(part_from_spec(spec))
        except MassModelError as e:
            problems.append((i, str(spec.get("kind")) if isinstance(spec, Mapping) else "?", str(e)))
    if problems:
        raise MassModelPartsError("; ".join(f"part {i} ({kind}): {message}" for i, kind, message in problems), problems)
    props = mass_properties(parts)
    if rigid_body and props.principal is None:
        raise MassModelError(props.principal_note)
    return props


# --------------------------------------------------------------------------------------------
# Bus + boom + tip mass
# --------------------------------------------------------------------------------------------

BOOM_AXES = ("x", "y", "z")
BOOM_SCAN_POINTS = 200
"""The target function is scanned at this many boom lengths (0 and a geometric grid up to
max_length_m) to find the first crossing, then refined by brentq; no monotonicity assumed."""
BOOM_XTOL_M = 1e-9
"""Default tolerance on the boom length (m)."""


def boom_model(bus_mass_kg: float, bus_size_m: npt.ArrayLike, boom_length_m: float, boom_mass_per_length_kg_m: float,
               tip_mass_kg: float, boom_axis: str = "x") -> list[Part]:
    """Parts of a bus (box centred at the origin) + boom (rod from the bus face along +axis) + tip mass.

    Parameters
    ----------
    bus_mass_kg : float  bus_size_m : (3,) edges along x, y, z (m).
    boom_length_m : float (m)  boom_mass_per_length_kg_m : float (kg/m), >= 0.
    tip_mass_kg : float >= 0  at the boom's end.  boom_axis : 'x' (radial, the classic), 'y' or 'z'.
    """
    if boom_axis not in BOOM_AXES:
        raise MassModelError(f"boom_axis must be one of {', '.join(BOOM_AXES)}; found {boom_axis!r}")
    length = finite_float(boom_length_m, "boom_length_m", MassModelError)
    rho = finite_float(boom_mass_per_length_kg_m, "boom_mass_per_length_kg_m", MassModelError)
    tip = finite_float(tip_mass_kg, "tip_mass_kg", MassModelError)
    for name, v in (("boom_length_m", length), ("boom_mass_per_length_kg_m", rho), ("tip_mass_kg", tip)):
        if v < 0:
            raise MassModelError(f"{name} must be >= 0, found {v:g}")
    bus = box(bus_mass_kg, bus_size_m, name="bus")
    k = BOOM_AXES.index(boom_axis)
    return [bus] + boom_parts(0.5 * bus.dimensions_m["size_m"][k], length, rho, tip, boom_axis)


def boom_parts(root_m: float, boom_length_m: float, boom_mass_per_length_kg_m: float, tip_mass_kg: float,
               boom_axis: str = "x") -> list[Part]:
    """The boom (a rod from root_m along +axis, m) and the tip mass at its end; none of a zero length or mass.

    root_m is the boom root's distance from the structure origin along the axis (m): half the bus edge
    for :func:`boom_model`'s bus face.
    """
    if boom_axis not in BOOM_AXES:
        raise MassModelError(f"boom_axis must be one of {', '.join(BOOM_AXES)}; found {boom_axis!r}")
    face, length, rho, tip = float(root_m), float(boom_length_m), float(boom_mass_per_length_kg_m), float(tip_mass_kg)
    e = np.zeros(3)
    e[BOOM_AXES.index(boom_axis)] = 1.0
    parts = []
    # the rod's own axis is part z; turn it onto the boom axis (part z -> structure e_k)
    # rows of A_P/S are the part axes in structure components: row 3 (part z) = e_k, det +1
    turn = {"x": np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),
            "y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
            "z": np.eye(3)}[boom_axis]
    if rho > 0 and length > 0:
        parts.append(rod(rho * length, length, (face + 0.5 * length) * e, dcm_part_from_structure=turn, name="boom"))
    if tip > 0:
        parts.append(point_mass(tip, (face + length) * e, name="tip"))
    return parts


@dataclass(frozen=True)
class BoomDesign:
    """A boom length that meets a target, and the design it gives.

    Attributes
    ----------
    boom_length_m : float  (m), to xtol_m.
    target : str  'pitch_period_s' or 'stability_margin'.
    target_value : float  the requested value (s, or dimensionless).
    achieved_value : float  the value at boom_length_m.
    xtol_m : float
    mass_properties : MassProperties
    moments_kg_m2 : (3,)  [Ix, Iy, Iz] about structure (LVLH-aligned) axes (kg m^2).
    k : (Kx, Ky, Kz)
    verdict : str
    pitch_period_s : float or None  2 pi / (n sqrt(3 Kz)), None when Kz <= 0.
    stability_margin : float  signed distance to the nearest boundary in the Kx-Ky plane
        (core.stability.k_plane.KPlaneMargins.signed_margin: > 0 stable).
    """

    boom_length_m: float
    target: str
    target_value: float
    achieved_value: float
    xtol_m: float
    mass_properties: MassProperties
    moments_kg_m2: np.ndarray
    k: tuple
    verdict: str
    pitch_period_s: float | None
    stability_margin: float


def _evaluate(args: tuple[Any, ...], length: float, n: float) -> tuple[Any, ...]:
    bus_mass_kg, bus_size_m, boom_mass_per_length_kg_m, tip_mass_kg, boom_axis = args
    mp = mass_properties(boom_model(bus_mass_kg, bus_size_m, length, boom_mass_per_length_kg_m, tip_mass_kg, boom_axis))
    if mp.principal is None:  # e.g. a vanishing bus that leaves the boom and tip on a line
        raise InertiaNotPhysicalError(f"the bus, boom and tip are no rigid body at boom length {length:g} m: "
                                      f"{mp.principal_note}")
    j = mp.inertia_tensor_kg_m2
    moments = principal_moments(np.diag(j).copy(), name="boom design inertia_kg_m2")
    # the moments passed the triangle inequality, so |K| <= 1 but for rounding; a flat bus with a
    # long boom is a lamina (Kx = -1 exactly) whose rounding grows with (Iy + Iz) / Ix: clip it
    kx, ky, kz = (min(1.0, max(-1.0, float(v))) for v in k_parameters(*moments))
    margins = k_plane_margins(kx, ky, kz)
    period = 2.0 * math.pi / (n * math.sqrt(3.0 * kz)) if kz > 0 else None
    return mp, moments, (kx, ky, kz), margins, period


def boom_length_for_target(bus_mass_kg: float, bus_size_m: npt.ArrayLike, boom_mass_per_length_kg_m: float,
                           tip_mass_kg: float, mean_motion_rad_s: float, *, target_pitch_period_s: float | None = None,
                           target_margin: float | None = None, boom_axis: str = "x", max_length_m: float = 100.0,
                           xtol_m: float = BOOM_XTOL_M) -> BoomDesign:
    """Shortest boom length in [0, max_length_m] that reaches a target pitch period or margin.

    Pitch period: the shortest length at which the period equals the target (a root).
    Margin: the shortest length at which the signed margin is at least the target (0 if the
    bus alone has it).

    Structure axes are LVLH-aligned at the nominal attitude (x radial), so the moments are
    the diagonal of the model's tensor (the model is symmetric about the boom axis: no
    products of inertia).

    Parameters
    ----------
    bus_mass_kg, bus_size_m, boom_mass_per_length_kg_m, tip_mass_kg, boom_axis : see boom_model.
    mean_motion_rad_s : float  orbit mean motion n (rad/s).
    target_pitch_period_s : float  pitch period 2 pi / (n sqrt(3 Kz)) to reach (s), or
    target_margin : float  signed K-plane distance to the nearest boundary to reach
        (dimensionless, > 0 means stable with that margin); exactly one of the two.
    max_length_m : float  longest boom considered (m).  xtol_m : float  tolerance (m).

    Returns
    -------
    BoomDesign

    Raises
    ------
    MassModelError  if the target is not reached by any length in [0, max_length_m], saying
        which values the lengths do reach.
    """
    n = positive_float(mean_motion_rad_s, "mean_motion_rad_s", MassModelError)
    lmax = positive_float(max_length_m, "max_length_m", MassModelError)
    xtol = positive_float(xtol_m, "xtol_m", MassModelError)
    if (target_pitch_period_s is None) == (target_margin is None):
        raise MassModelError("give exactly one of target_pitch_period_s, target_margin")
    args = (bus_mass_kg, bus_size_m, boom_mass_per_length_kg_m, tip_mass_kg, boom_axis)
    if target_pitch_period_s is not None:
        target, value = "pitch_period_s", positive_float(target_pitch_period_s, "target_pitch_period_s", MassModelError)
        w_target = 2.0 * math.pi / value

        def f(length):  # pitch frequency minus the target's; the frequency is 0 while Kz <= 0
            kz = _evaluate(args, length, n)[2][2]
            return n * math.sqrt(3.0 * max(kz, 0.0)) - w_target
    else:
        target, value = "stability_margin", finite_float(target_margin, "target_margin", MassModelError)

        def f(length):
            return _evaluate(args, length, n)[3].signed_margin - value

    grid = np.concatenate([[0.0], np.geomspace(lmax * 1e-4, lmax, BOOM_SCAN_POINTS - 1)])
    vals = np.array([f(x) for x in grid])
    if target == "stability_margin" and vals[0] >= 0.0:
        root = 0.0  # the bus alone has the margin: the shortest boom that reaches it is none
    elif vals[0] == 0.0:
        root = 0.0
    else:
        change = np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))
        if change.size == 0:
            if target == "pitch_period_s":
                with np.errstate(invalid="ignore"):  # a target too short for a float frequency: inf - inf
                    w = vals + w_target
                have = sorted(2.0 * math.pi / x if x > 0 else math.inf for x in (w.min(), w.max()))
                limit = 2.0 * math.pi / (n * math.sqrt(3.0))
                reach = f"target pitch period {value:.6g} s is not reachable with boom lengths 0 to {lmax:g} m: "
                if math.isinf(have[0]):  # no length gives a pitch oscillation: there is no period to name
                    raise MassModelError(reach + "expected a boom length at which pitch oscillates, found none "
                                         f"(pitch is not stable at any length from 0 to {lmax:g} m)")
                raise MassModelError(
                    f"{reach}expected between {have[0]:.6g} s and {have[1]:.6g} s (a long boom tends to "
                    f"2 pi / (n sqrt 3) = {limit:.6g} s), found target {value:.6g} s")
            raise MassModelError(
                f"target stability margin {value:.6g} is not reachable with boom lengths 0 to {lmax:g} m: "
                f"expected at most {(vals + value).max():.6g} (the best margin over those lengths), "
                f"found target {value:.6g}")
        i = int(change[0])
        root = float(grid[i + 1]) if vals[i + 1] == 0.0 else float(brentq(f, grid[i], grid[i + 1], xtol=xtol))
    mp, moments, k, margins, period = _evaluate(args, root, n)
    achieved = period if target == "pitch_period_s" else margins.signed_margin
    return BoomDesign(
        boom_length_m=root, target=target, target_value=value,
        achieved_value=achieved if achieved is not None else math.inf, xtol_m=xtol, mass_properties=mp,
        moments_kg_m2=moments, k=k, verdict=margins.verdict, pitch_period_s=period,
        stability_margin=margins.signed_margin,
    )
