"""Stability of the linearised motion: per-mode verdicts, the eight regions, the Kx-Ky map.

Conditions (docs/physics.md#stability-conditions, all together for marginal stability with gravity gradient):
    Kz > 0;  Kx Ky > 0;  b = 1 + 3Ky + KxKy > 0;  b^2 - 16 KxKy > 0.

Region numbering (Kx horizontal, Ky vertical; docs/physics.md#regions gives the groups, this module fixes
the numbers, going round the origin from the Lagrange region):

    1  Lagrange          Kx > 0, Ky > 0, Ky > Kx                    stable
    2  DeBra-Delp        Kx < 0, Ky < 0, Ky > Kx, curve met         stable
    3  roll-yaw unstable Kx < 0, Ky > 0 (real divergence)           pitch stable
    4  roll-yaw unstable Kx < 0, Ky < 0, Ky > Kx, curve failed       pitch stable
    5  all unstable      Kx > 0, Ky < 0                              roll-yaw real divergence
    6  pitch unstable    Kx > 0, Ky > 0, Ky < Kx                     roll-yaw stable
    7  all unstable      Kx < 0, Ky < 0, Ky < Kx, curve failed       roll-yaw real or oscillatory
    8  pitch unstable    Kx < 0, Ky < 0, Ky < Kx, curve met          roll-yaw stable

"Curve met" means the roll-yaw pair is stable: b > 0 and b^2 > 16 KxKy. A point within
``tol`` of Kx = 0, Ky = 0, Kz = 0 or the stability curve b = 4 sqrt(KxKy) is on a boundary:
region 0 (``None`` in results), and the mode that is neutral there is reported as neutral.
"""

from typing import cast

import numpy as np
import numpy.typing as npt

from core._records import frozen_dataclass
from core._types import FloatArray, IntArray, Real
from core.linear.rigid_body import check_model

BOUNDARY_TOL = 1e-10
"""Default half-width of a boundary in K units (dimensionless). K parameters computed from
moments given to ~15 digits carry errors ~1e-15, so 1e-10 catches exact boundaries such as
Iy = Iz while no physical design is that close by accident."""

STABLE, NEUTRAL, UNSTABLE = 0, 1, 2
VERDICTS = ("stable", "neutral", "unstable")

REGION_NAMES = {
    0: "boundary",
    1: "Lagrange",
    2: "DeBra-Delp",
    3: "roll-yaw unstable (real divergence)",
    4: "roll-yaw unstable (oscillatory divergence)",
    5: "pitch and roll-yaw unstable (Kx Ky < 0: real divergence)",
    6: "pitch unstable (Kx > Ky > 0)",
    7: "pitch and roll-yaw unstable (Kx Ky > 0, curve failed)",
    8: "pitch unstable (Ky < Kx < 0)",
}
"""Region id -> name; 0 is a point on a boundary. Names that share a verdict say what sets them
apart: how the roll-yaw pair fails (5: Kx Ky < 0, a real root; 7: Kx Ky > 0 but the sum or
discriminant condition fails) or on which side of Kx = 0 the pitch-unstable point lies (6, 8)."""

REGION_STABLE = {1: True, 2: True, 3: False, 4: False, 5: False, 6: False, 7: False, 8: False}


def kz_from_kx_ky(kx: npt.ArrayLike, ky: npt.ArrayLike) -> FloatArray:
    """Kz = (Ky - Kx) / (1 - Kx Ky); NaN at the corners Kx Ky = 1 where it is undefined."""
    kx = np.asarray(kx, dtype=float)
    ky = np.asarray(ky, dtype=float)
    den = 1.0 - kx * ky
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(den) > 1e-15, (ky - kx) / np.where(den == 0, 1.0, den), np.nan)


_Floats4 = tuple[float, float, float, float]


def condition_values(kx: Real, ky: Real, kz: Real) -> tuple[Real, Real, Real, Real]:
    """The four GG condition values (each must be > 0 for stability), elementwise."""
    if not (type(kx) is float and type(ky) is float and type(kz) is float):  # floats: plain arithmetic, same values
        kx, ky, kz = (np.asarray(v, dtype=float) for v in (kx, ky, kz))
    c = kx * ky
    b = 1.0 + 3.0 * ky + c
    return kz, c, b, b * b - 16.0 * c


def mode_codes(kx: npt.ArrayLike, ky: npt.ArrayLike, kz: npt.ArrayLike, model: str = "gravity_gradient",
               tol: float = BOUNDARY_TOL) -> tuple[IntArray, IntArray]:
    """Per-mode verdict codes (pitch, roll_yaw) as int8 arrays: 0 stable, 1 neutral, 2 unstable."""
    check_model(model)
    kx, ky, kz = (np.asarray(v, dtype=float) for v in (kx, ky, kz))
    shape = np.broadcast(kx, ky, kz).shape
    c_zero = (np.abs(kx) <= tol) | (np.abs(ky) <= tol)
    c = kx * ky
    if model == "torque_free":
        pitch = np.full(shape, NEUTRAL, dtype=np.int8)  # az'' = 0: a double zero root
        repeated = np.abs(1.0 - c) <= tol  # lambda^2 = -n^2 twice
        ry = np.where(c_zero | repeated, NEUTRAL, np.where(c > 0, STABLE, UNSTABLE)).astype(np.int8)
        return pitch, ry
    pitch = np.where(np.abs(kz) <= tol, NEUTRAL, np.where(kz > 0, STABLE, UNSTABLE))
    pitch = np.where(np.isnan(kz), NEUTRAL, pitch).astype(np.int8)
    _, _, b, disc = condition_values(kx, ky, kz)
    ry = np.full(shape, UNSTABLE, dtype=np.int8)
    # c ~ 0: roots x = 0 (neutral) and x = -b.
    ry = np.where(c_zero & (b > -tol), NEUTRAL, ry)
    interior = ~c_zero & (c > 0) & (b > 0)
    ry = np.where(interior & (disc > tol), STABLE, ry)
    ry = np.where(interior & (np.abs(disc) <= tol), NEUTRAL, ry)  # repeated imaginary pair
    return pitch, ry.astype(np.int8)


def overall_code(pitch: npt.ArrayLike, roll_yaw: npt.ArrayLike) -> IntArray:
    """Unstable if any mode is, else neutral if any is, else stable."""
    return np.maximum(pitch, roll_yaw)


# Regions from the sign bits by a 16-entry table: the table of the module docstring, and
# about 6x faster per point than a chain of np.where / np.select.

_REGION_TABLE = np.array([7, 5, 3, 6, 4, 5, 3, 1, 8, 5, 3, 6, 2, 5, 3, 1], dtype=np.int8)
"""Region by index (Kx > 0) + 2 (Ky > 0) + 4 (Kz > 0) + 8 (roll-yaw stable). Combinations that
cannot occur off a boundary (Ky > 0 > Kx with Kz < 0, a stable roll-yaw pair with KxKy < 0,
...) take the region their signs give."""
_REGION_LIST: list[int] = _REGION_TABLE.tolist()


def region_ids_from_codes(kx: npt.ArrayLike, ky: npt.ArrayLike, kz: npt.ArrayLike, pitch: npt.ArrayLike,
                          roll_yaw: npt.ArrayLike, tol: float = BOUNDARY_TOL) -> IntArray:
    """Region ids (0 on a boundary) given (pitch, roll_yaw) = mode_codes(kx, ky, kz, tol=tol).

    Parameters
    ----------
    kx, ky, kz : arrays  K parameters (dimensionless), same shape.
    pitch, roll_yaw : int8 arrays  gravity-gradient mode codes of those points.
    """
    kx, ky, kz = (np.asarray(v, dtype=float) for v in (kx, ky, kz))
    idx = (kx > 0).view(np.uint8) + 2 * (ky > 0).view(np.uint8)
    idx += 4 * (kz > 0).view(np.uint8) + 8 * (np.asarray(roll_yaw) == STABLE).view(np.uint8)
    on_boundary = (np.abs(kx) <= tol) | (np.abs(ky) <= tol) | (np.abs(kz) <= tol) | np.isnan(kz)
    on_boundary |= (np.asarray(pitch) == NEUTRAL) | (np.asarray(roll_yaw) == NEUTRAL)
    return np.where(on_boundary, np.int8(0), _REGION_TABLE[idx])


def _mode_codes_one(kx: float, ky: float, kz: float, model: str, tol: float) -> tuple[int, int]:
    """mode_codes of one design in plain float arithmetic (numpy on 0-d arrays costs ~1 us a call).

    The same tests in the same order; tests/core/stability/test_stability_scalar.py checks the two agree.
    """
    c_zero = abs(kx) <= tol or abs(ky) <= tol
    c = kx * ky
    if model == "torque_free":
        return NEUTRAL, NEUTRAL if c_zero or abs(1.0 - c) <= tol else (STABLE if c > 0 else UNSTABLE)
    pitch = NEUTRAL if abs(kz) <= tol or kz != kz else (STABLE if kz > 0 else UNSTABLE)
    _, _, b, disc = cast(_Floats4, condition_values(kx, ky, kz))  # floats in, floats out
    ry = UNSTABLE
    if c_zero and b > -tol:
        ry = NEUTRAL
    elif not c_zero and c > 0 and b > 0:
        if disc > tol:
            ry = STABLE
        elif abs(disc) <= tol:
            ry = NEUTRAL
    return pitch, ry


def _region_id_one(kx: float, ky: float, kz: float, pitch: int, roll_yaw: int, tol: float) -> int:
    """region_ids_from_codes of one design in plain float arithmetic (checked against it by the same test)."""
    if (abs(kx) <= tol or abs(ky) <= tol or abs(kz) <= tol or kz != kz
            or pitch == NEUTRAL or roll_yaw == NEUTRAL):
        return 0
    return _REGION_LIST[(kx > 0) + 2 * (ky > 0) + 4 * (kz > 0) + 8 * (roll_yaw == STABLE)]


def region_ids(kx: npt.ArrayLike, ky: npt.ArrayLike, kz: npt.ArrayLike | None = None, tol: float = BOUNDARY_TOL,
               codes: tuple[IntArray, IntArray] | None = None) -> IntArray:
    """Region id 1-8 of the GG stability diagram per point (0 on a boundary), vectorised.

    Parameters
    ----------
    kx, ky : array  K parameters (dimensionless); kz defaults to kz_from_kx_ky(kx, ky).
    codes : (pitch, roll_yaw) from mode_codes(kx, ky, kz, "gravity_gradient", tol), if the
        caller has them already.
    """
    kx = np.asarray(kx, dtype=float)
    ky = np.asarray(ky, dtype=float)
    kz = kz_from_kx_ky(kx, ky) if kz is None else np.asarray(kz, dtype=float)
    pitch, ry = mode_codes(kx, ky, kz, "gravity_gradient", tol) if codes is None else codes
    return region_ids_from_codes(kx, ky, kz, pitch, ry, tol)


def boundaries_at(kx: float, ky: float, kz: float, tol: float = BOUNDARY_TOL,
                  values: tuple[Real, Real, Real, Real] | None = None) -> list[str]:
    """Names of the diagram boundaries a single point lies on (within tol).

    values : condition_values(kx, ky, kz), if the caller has them already.
    """
    names = []
    if abs(kx) <= tol:
        names.append("Kx = 0")
    if abs(ky) <= tol:
        names.append("Ky = 0")
    if kz != kz or abs(kz) <= tol:  # NaN at Kx Ky = 1
        names.append("Kz = 0 (Ky = Kx)")
    _, c, b, disc = condition_values(kx, ky, kz) if values is None else values
    if c > 0 and b > 0 and abs(float(disc)) <= tol:
        names.append("(1 + 3Ky + KxKy)^2 = 16 KxKy")
    return names


@frozen_dataclass
class Condition:
    """One stability condition: expression, its value, whether it holds (value > 0)."""

    name: str
    expression: str
    value: float
    satisfied: bool


@frozen_dataclass
class StabilityResult:
    """Verdicts for one design.

    verdict, pitch, roll_yaw : 'stable' | 'neutral' | 'unstable'
    region_id : int | None  1-8 (None on a boundary); region_name : str. The region is the
        point's place on the gravity-gradient diagram, whatever the model.
    boundaries : list of boundary names the point lies on
    conditions : list of Condition; failed : names of the conditions that fail
    roll_yaw_divergence : None, 'real' or 'oscillatory' (how an unstable roll-yaw pair grows)
    """

    model: str
    k: tuple
    verdict: str
    pitch: str
    roll_yaw: str
    region_id: int | None
    region_name: str
    boundaries: list
    conditions: list
    failed: list
    roll_yaw_divergence: str | None


def classify(kx: float, ky: float, kz: float, model: str = "gravity_gradient",
             tol: float = BOUNDARY_TOL) -> StabilityResult:
    """Classify one design from its K parameters (see the module docstring)."""
    kx, ky, kz = float(kx), float(ky), float(kz)
    check_model(model)
    p, r = _mode_codes_one(kx, ky, kz, model, tol)
    overall = max(p, r)  # overall_code
    # the region is of the gravity-gradient diagram whatever the model: reuse the codes when they are its
    gg_codes = (p, r) if model == "gravity_gradient" else _mode_codes_one(kx, ky, kz, "gravity_gradient", tol)
    rid = _region_id_one(kx, ky, kz, *gg_codes, tol)
    kz_v, c, b, disc = cast(_Floats4, condition_values(kx, ky, kz))  # floats in, floats out
    product_ok = c > 0 and abs(kx) > tol and abs(ky) > tol
    if model == "gravity_gradient":
        conditions = [
            Condition("pitch", "Kz > 0", kz_v, kz_v > tol),
            Condition("roll_yaw_product", "Kx Ky > 0", c, product_ok),
            Condition("roll_yaw_sum", "1 + 3Ky + KxKy > 0", b, b > tol),
            Condition("roll_yaw_discriminant", "(1 + 3Ky + KxKy)^2 - 16 KxKy > 0", disc, disc > tol),
        ]
    else:
        conditions = [
            Condition("pitch", "no restoring torque about the orbit normal (az'' = 0)", 0.0, False),
            Condition("roll_yaw_product", "Kx Ky > 0", c, product_ok),
        ]
    divergence = None
    if r == UNSTABLE:
        if model == "gravity_gradient" and c > 0 and disc < 0:
            divergence = "oscillatory"
        else:
            divergence = "real"
    return StabilityResult(
        model=model,
        k=(kx, ky, kz),
        verdict=VERDICTS[overall],
        pitch=VERDICTS[p],
        roll_yaw=VERDICTS[r],
        region_id=rid or None,
        region_name=REGION_NAMES[rid],
        boundaries=boundaries_at(kx, ky, kz, tol, (kz_v, c, b, disc)),
        conditions=conditions,
        failed=[cd.name for cd in conditions if not cd.satisfied],
        roll_yaw_divergence=divergence,
    )


def stability_curve(num: int = 401) -> dict[str, FloatArray]:
    """Points of (1 + 3Ky + KxKy)^2 = 16 KxKy inside the square, as two branches.

    With s = 3 + Kx the curve is s^2 Ky^2 + (2 s - 16 Kx) Ky + 1 = 0, real for Kx <= 0.
    Returns {"upper": (N, 2) array (b = +4 sqrt(KxKy), the DeBra-Delp boundary),
             "lower": (M, 2) array (b = -4 sqrt(KxKy))}, points with |Ky| <= 1.
    """
    kx = np.linspace(-1.0, 0.0, num)
    s = 3.0 + kx
    p = 2.0 * s - 16.0 * kx
    root = np.sqrt(np.maximum(p * p - 4.0 * s * s, 0.0))
    upper = (-p + root) / (2.0 * s * s)
    lower = (-p - root) / (2.0 * s * s)
    out = {}
    for name, ky in (("upper", upper), ("lower", lower)):
        keep = ky >= -1.0
        out[name] = np.column_stack([kx[keep], ky[keep]])
    return out


def boundary_curves(num: int = 401) -> dict[str, FloatArray]:
    """All diagram boundaries as point lists (N, 2) of (Kx, Ky) in the physical square."""
    line = np.linspace(-1.0, 1.0, 3)
    zeros = np.zeros_like(line)
    curves = {
        "kx_zero": np.column_stack([zeros, line]),
        "ky_zero": np.column_stack([line, zeros]),
        "kz_zero": np.column_stack([line, line]),
    }
    curve = stability_curve(num)
    curves["stability_curve_upper"] = curve["upper"]
    curves["stability_curve_lower"] = curve["lower"]
    return curves


def stability_map(kx: npt.ArrayLike, ky: npt.ArrayLike, tol: float = BOUNDARY_TOL) -> dict[str, FloatArray | IntArray]:
    """Vectorised classification of (Kx, Ky) points: region ids and verdict codes.

    Returns dict with int8 arrays region_id (0 = boundary), verdict, pitch, roll_yaw
    (0 stable, 1 neutral, 2 unstable), and kz.
    """
    kx = np.asarray(kx, dtype=float)
    ky = np.asarray(ky, dtype=float)
    kz = kz_from_kx_ky(kx, ky)
    pitch, ry = mode_codes(kx, ky, kz, "gravity_gradient", tol)
    return {
        "kz": kz,
        "region_id": region_ids(kx, ky, kz, tol, codes=(pitch, ry)),
        "verdict": overall_code(pitch, ry),
        "pitch": pitch,
        "roll_yaw": ry,
    }
