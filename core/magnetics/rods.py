"""Hysteresis rods: the Flatley-Henretty model, apparent and material parameters, the loop.

Model (Flatley and Henretty, "A magnetic hysteresis model", NASA CP-3299, 1995): the limiting
loop of a rod in the field H along its axis (A/m) is

    B = (2 Bs / pi) atan(k (H + Hc))  (descending branch),   B = (2 Bs / pi) atan(k (H - Hc))  (ascending),
    k = tan(pi Br / (2 Bs)) / Hc,

so B(0) = +-Br, B(-+Hc) = 0 and |B| < Bs. Inside the loop the differential form moves B with H
at the loop's slope times ((H - H_L) / (2 Hc))^2 (core.integrators.magnetics_rhs, which the
simulator compiles; :func:`hysteresis_loop` traces the loop with the same function).

Parameters are the rod's *apparent* values (what the rod shows in the external field, its
demagnetisation included): coercivity Hc (A/m), remanence Br (T), saturation Bs (T). From a
material's values and the rod's length and diameter, :func:`apparent_from_material` shears the
material loop by the demagnetising factor N of the prolate spheroid of the same aspect ratio
(Osborn, "Demagnetizing factors of the general ellipsoid", Phys. Rev. 67, 351, 1945):

    N = (ln(m + sqrt(m^2 - 1)) m / sqrt(m^2 - 1) - 1) / (m^2 - 1),  m = length / diameter > 1,

about (ln(2 m) - 1) / m^2 for long rods. The external field is H = H_in + N M with M = B / mu0 - H_in.
"""

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

from core._validate import finite_array, finite_float, positive_float
from core.errors import InputError
from core.integrators.magnetics_rhs import MU0_H_M, trace_rod

__all__ = [
    "HYMU80", "HysteresisLoop", "HysteresisRod", "MaterialValues", "apparent_from_material", "demagnetising_factor",
    "hysteresis_loop", "hysteresis_rod", "limiting_loop", "rod_from_material",
]


@dataclass(frozen=True)
class HysteresisRod:
    """A hysteresis rod with its apparent loop parameters.

    Attributes
    ----------
    axis : (3,) array  Unit vector along the rod in body axes (principal axes in the simulator).
    volume_m3 : float  Rod volume (m^3), >= 0; 0 makes a probe that feels the field but exerts no torque.
    coercivity_a_m : float  Hc (A/m), > 0.
    remanence_t : float  Br (T), 0 < Br < Bs.
    saturation_t : float  Bs (T), > 0.
    """

    axis: np.ndarray
    volume_m3: float
    coercivity_a_m: float
    remanence_t: float
    saturation_t: float

    @property
    def k_m_a(self) -> float:
        """k = tan(pi Br / (2 Bs)) / Hc (m/A)."""
        return math.tan(0.5 * math.pi * self.remanence_t / self.saturation_t) / self.coercivity_a_m

    def moment_a_m2(self, b_t: npt.ArrayLike) -> np.ndarray:
        """Magnetic moment B V / mu0 along the axis (A m^2, body axes) for flux densities b_t (T), (..., 3)."""
        return np.asarray(b_t, dtype=float)[..., None] * (self.volume_m3 / MU0_H_M) * self.axis


@dataclass(frozen=True)
class MaterialValues:
    """A soft magnetic material's (intrinsic) loop: Hc (A/m), Br (T), Bs (T)."""

    coercivity_a_m: float
    remanence_t: float
    saturation_t: float


HYMU80 = MaterialValues(1.59, 0.35, 0.73)
"""HyMu-80 (permalloy) material values often used for rods (e.g. Gerhardt and Palo, SSC 2010)."""


MIN_REMANENCE_RATIO = 1e-9
"""Br / Bs below this leaves no loop to speak of (real rods: 0.01-0.9), and its slope k underflows."""


def _loop_values(hc: Any, br: Any, bs: Any, prefix: str = "") -> tuple[float, float, float]:
    hc = positive_float(hc, f"{prefix}coercivity_a_m")
    br = positive_float(br, f"{prefix}remanence_t")
    bs = positive_float(bs, f"{prefix}saturation_t")
    if not br < bs:
        raise InputError(f"{prefix}remanence_t must be below saturation_t: expected Br < Bs, found Br = {br:g} T, "
                         f"Bs = {bs:g} T")
    if br / bs < MIN_REMANENCE_RATIO:
        raise InputError(f"{prefix}remanence_t is too small against saturation_t for a hysteresis loop: expected "
                         f"Br / Bs >= {MIN_REMANENCE_RATIO:g}, found Br = {br:g} T, Bs = {bs:g} T")
    if not math.isfinite(math.tan(0.5 * math.pi * br / bs) / hc):
        raise InputError(f"{prefix}coercivity_a_m is too small for the loop's slope k = tan(pi Br / 2 Bs) / Hc: "
                         f"expected a finite k, found Hc = {hc:g} A/m with Br / Bs = {br / bs:g}")
    return hc, br, bs


def _unit_axis(axis: Any, name: str = "axis") -> np.ndarray:
    a = finite_array(axis, name, shape=(3,))
    size = float(np.linalg.norm(a))
    if not size > 0.0:
        raise InputError(f"{name} must be a nonzero vector, found {a.tolist()}")
    return a / size


def hysteresis_rod(axis: npt.ArrayLike, volume_m3: float, coercivity_a_m: float, remanence_t: float,
                   saturation_t: float) -> HysteresisRod:
    """A HysteresisRod from apparent values after checking them (axis normalised; SI units).

    Raises InputError naming the value: Hc, Br, Bs > 0, Br < Bs, volume >= 0, axis nonzero.
    """
    vol = finite_float(volume_m3, "volume_m3")
    if vol < 0.0:
        raise InputError(f"volume_m3 must be >= 0, found {vol:g}")
    hc, br, bs = _loop_values(coercivity_a_m, remanence_t, saturation_t)
    return HysteresisRod(_unit_axis(axis), vol, hc, br, bs)


MAX_ASPECT = 1e6
"""The largest length / diameter of a rod given by material values (real rods: about 10-1000)."""


def demagnetising_factor(length_m: float, diameter_m: float) -> float:
    """Axial demagnetising factor N of the prolate spheroid with the rod's aspect ratio (Osborn 1945).

    m = length / diameter; N = 1/3 for m = 1 (a sphere), (ln(m + sqrt(m^2 - 1)) m / sqrt(m^2 - 1) - 1)
    / (m^2 - 1) for m > 1. A cylinder's N differs somewhat (Chen, Brug and Goldfarb, IEEE Trans. Magn.
    27, 3601, 1991); the spheroid is the usual rod estimate. Raises InputError for m < 1 (a disc).
    """
    length = positive_float(length_m, "length_m")
    diameter = positive_float(diameter_m, "diameter_m")
    m = length / diameter
    if m < 1.0:
        raise InputError(f"a rod needs length_m >= diameter_m, found length {length:g} m, diameter {diameter:g} m")
    if not m <= MAX_ASPECT:
        raise InputError(f"a rod's length_m / diameter_m must be at most {MAX_ASPECT:g} (a wire beyond it is no "
                         f"rod the formula describes), found length {length:g} m, diameter {diameter:g} m")
    if m - 1.0 < 1e-6:
        return 1.0 / 3.0
    r = math.sqrt(m * m - 1.0)
    return (m / r * math.log(m + r) - 1.0) / (m * m - 1.0)


def apparent_from_material(material: MaterialValues, length_m: float, diameter_m: float) -> tuple[float, float, float]:
    """(Hc, Br, Bs) apparent of a rod of the material, by its demagnetising factor N.

    The rod's loop in the external field H = H_in + N (B / mu0 - H_in) is the material's sheared:
    B = 0 at H_in = -Hc gives Hc_app = (1 - N) Hc; the remanence is the material's descending branch
    where H = 0, i.e. H_in = -N B / (mu0 (1 - N)) (about mu0 Hc / N for a long rod); the saturation
    is unchanged. These reproduce the sheared loop's coercivity, remanence and asymptote; measured
    rods often show a larger apparent Hc (eddy currents, stress), so measured apparent values win.
    """
    hc, br, bs = _loop_values(material.coercivity_a_m, material.remanence_t, material.saturation_t, "material ")
    n = demagnetising_factor(length_m, diameter_m)
    k = math.tan(0.5 * math.pi * br / bs) / hc

    def gap(b):  # material descending branch minus b, at the H_in that makes the external H zero
        return 2.0 * bs / math.pi * math.atan(k * (-n * b / (MU0_H_M * (1.0 - n)) + hc)) - b

    return (1.0 - n) * hc, float(brentq(gap, 0.0, br, xtol=1e-15 * bs, rtol=1e-14)), bs


def rod_from_material(axis: npt.ArrayLike, material: MaterialValues, length_m: float, diameter_m: float,
                      volume_m3: float | None = None) -> HysteresisRod:
    """A HysteresisRod of a material, length and diameter (apparent values by apparent_from_material).

    volume_m3 : float or None  Default the cylinder's pi d^2 L / 4 (m^3).
    """
    hc, br, bs = apparent_from_material(material, length_m, diameter_m)
    vol = math.pi * float(diameter_m) ** 2 * float(length_m) / 4.0 if volume_m3 is None else volume_m3
    return hysteresis_rod(axis, vol, hc, br, bs)


def limiting_loop(rod: HysteresisRod, h_a_m: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(descending, ascending) branches of the limiting loop (T) at fields h_a_m (A/m), analytic."""
    h = np.asarray(h_a_m, dtype=float)
    s = 2.0 * rod.saturation_t / math.pi
    k = rod.k_m_a
    return s * np.arctan(k * (h + rod.coercivity_a_m)), s * np.arctan(k * (h - rod.coercivity_a_m))


@dataclass(frozen=True)
class HysteresisLoop:
    """One cycle of a rod's loop traced by the simulator's rod model.

    Attributes
    ----------
    h_a_m : (S,) array  Fields from -h_max to +h_max (A/m).
    b_descending_t : (S,) array  B (T) coming down from +h_max, at h_a_m.
    b_ascending_t : (S,) array  B (T) going up from -h_max, at h_a_m.
    loop_area_j_m3 : float  Closed integral of H dB over the cycle: energy per cycle per volume (J/m^3).
    limiting_area_j_m3 : float  The area between the analytic limiting branches from -h_max to +h_max
        (J/m^3); the traced loop leaves them near +-h_max to turn, so its area is a little smaller.
        Over the whole loop (h_max -> infinity) the branches are 2 Hc apart at every B: 4 Hc Bs.
    """

    h_a_m: np.ndarray
    b_descending_t: np.ndarray
    b_ascending_t: np.ndarray
    loop_area_j_m3: float
    limiting_area_j_m3: float


MAX_RISE_PER_STEP = 0.02
"""The largest rise of B per RK4 step of a loop's trace, as a fraction of Bs."""
MAX_H_STEP = 0.25
"""The largest RK4 step in H of a loop's trace, as a fraction of Hc: the differential form is stiff where the
branches meet, and 11 samples over +-600 A/m of a 1.6 A/m rod once traced B to 12,000 T with 8 steps a sample."""
MAX_TRACE_STEPS = 20_000_000
"""RK4 steps a loop's trace may take (about 2 s): a steeper loop needs fewer samples or a smaller h_max."""
LOOP_SUBSTEPS = 8
"""RK4 steps in H per sample interval when tracing a loop: with 4001 samples over 1200 A/m the
step is 0.04 A/m, and the traced branches match the analytic ones to ~1e-12 T."""
MAX_LOOP_SAMPLES = 100_001


def _area(h: np.ndarray, b_desc: np.ndarray, b_asc: np.ndarray) -> float:
    """Area between the branches, integral of (B_desc - B_asc) dH (J/m^3): the closed integral of
    H dB up the ascending branch and back down the descending one, closed at +-h_max (trapezoids)."""
    return float(np.trapezoid(b_desc - b_asc, h))


def hysteresis_loop(rod: HysteresisRod, h_max_a_m: float = 600.0, samples: int = 4001) -> HysteresisLoop:
    """Trace one cycle -h_max..+h_max with the compiled rod model after magnetising to +h_max.

    From the demagnetised state (B = 0 at H = 0) H rises to +h_max, then falls to -h_max (the
    descending branch) and rises back to +h_max (the ascending branch); with h_max several Hc the
    cycle is the limiting loop. The area is the closed integral of H dB (J/m^3).
    """
    if not isinstance(rod, HysteresisRod):
        raise InputError(f"rod must be a core.magnetics.HysteresisRod, found {type(rod).__name__}")
    h_max = positive_float(h_max_a_m, "h_max_a_m")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or not 3 <= samples <= MAX_LOOP_SAMPLES:
        raise InputError(f"samples must be an integer from 3 to {MAX_LOOP_SAMPLES}, found {samples!r}")
    h = np.linspace(-h_max, h_max, int(samples))
    hc, bs, k = rod.coercivity_a_m, rod.saturation_t, rod.k_m_a
    start = np.linspace(0.0, h_max, int(samples) // 2 + 2)
    # The steepest slope of the loop is (2 Bs / pi) k at H = -+Hc: substeps keep each RK4 step's rise
    # under MAX_RISE_PER_STEP of Bs, so a steep loop is resolved, not jumped over.
    dh = 2.0 * h_max / (int(samples) - 1)
    substeps = max(LOOP_SUBSTEPS, math.ceil(dh * k * 2.0 / math.pi / MAX_RISE_PER_STEP),
                   math.ceil(dh / (MAX_H_STEP * hc)))
    if substeps * int(samples) > MAX_TRACE_STEPS:
        raise InputError(f"the loop is too steep to trace over +-{h_max:g} A/m (slope k = {k:g} per A/m): expected "
                         f"at most {MAX_TRACE_STEPS} RK4 steps, found {substeps * int(samples)}; lower h_max_a_m")
    b_top = trace_rod(start, 0.0, hc, bs, k, substeps)[-1]
    desc = trace_rod(h[::-1].copy(), b_top, hc, bs, k, substeps)[::-1].copy()
    asc = trace_rod(h, desc[0], hc, bs, k, substeps)
    d_lim, a_lim = limiting_loop(rod, h)
    loop = HysteresisLoop(h, desc, asc, _area(h, desc, asc), _area(h, d_lim, a_lim))
    inside = np.all(np.abs(desc) <= bs) and np.all(np.abs(asc) <= bs) and loop.loop_area_j_m3 >= 0.0
    if not (inside and math.isfinite(loop.loop_area_j_m3)):
        raise InputError(f"the rod's loop could not be traced for Hc = {rod.coercivity_a_m:g} A/m, "
                         f"Br = {rod.remanence_t:g} T, Bs = {rod.saturation_t:g} T: expected |B| < Bs and a "
                         f"nonnegative area; found otherwise")
    return loop
