"""Every odd 2 pi-periodic pitch libration at one (Kz, e), found by a scan of the shooting residual.

The planar pitch equation (' = d/dnu, k = 1 + e cos nu; core.eccentric.pitch derives it)

    k alpha'' - 2 e sin nu (alpha' + 1) + 3 Kz sin alpha cos alpha = 0

is reversible: with alpha(nu) a solution, so is -alpha(-nu), and (the coefficients being 2 pi-periodic)
-alpha(2 pi - nu). An odd shot, alpha(0) = 0 and alpha'(0) = s, that also crosses the symmetry line at
nu = pi, F(s) = alpha(pi; s) = 0, has the same state at pi as its mirror image -alpha(2 pi - nu): they
are one solution, so alpha(2 pi - nu) = -alpha(nu) and the motion is 2 pi-periodic. Conversely every odd
periodic solution has alpha(pi) = 0 (alpha(pi) = -alpha(-pi) = -alpha(pi)).

**Only alpha(pi) = 0 is accepted, not alpha(pi) = j pi (j != 0).** The torque depends on alpha through
sin 2 alpha, so the reflection alpha -> j pi - alpha(-nu) is a symmetry too, and a shot with alpha(pi) = j pi
comes back as alpha(2 pi) = 2 j pi: the body turns j times relative to LVLH per orbit, a rotation, not a
libration; and it passes |alpha| = pi / 2 on the way, outside the librations asked for. Librations about the
flipped attitude alpha = pi (body x pointing down) are the ones below shifted by pi (alpha -> alpha + pi is a
symmetry): the same list, not reported twice.

**Range of s that holds every root.** The angular momentum about the orbit normal, per Iz N (N^2 = mu / p^3),
is h = k^2 (1 + alpha'), and the equation is h' = -(3/2) Kz k sin 2 alpha, so
|h(nu) - h(0)| <= (3/2) |Kz| (nu + e sin nu) whatever alpha does. A root has int_0^pi alpha' dnu = 0, i.e.
int_0^pi h / k^2 dnu = pi. With J = int_0^pi dnu / k^2 = pi / (1 - e^2)^(3/2), int_0^pi e sin nu / k^2 dnu =
2 e / (1 - e^2) and nu <= pi: |h(0) J - pi| <= B = (3/2) |Kz| (pi J + 2 e / (1 - e^2)), and
s = h(0) / (1 + e)^2 - 1. Every odd periodic solution, libration or rotation, has s in
[(pi - B) / (J (1 + e)^2) - 1, (pi + B) / (J (1 + e)^2) - 1]; the scan covers it (padded by SCAN_PAD).

**Scan and refinement.** F and dF/ds (the variational equation, delta(0) = 0, delta'(0) = 1) at SCAN_POINTS
evenly spaced s, one compiled half-orbit integration each (core.eccentric.pitch._residual). A sign change of
F brackets a root; a sign change of dF/ds with none of F brackets an extremum of F, located by Brent on dF/ds:
if F there has the other sign, the cell holds two roots (a pair about to meet at a fold), bracketed on
either side of it. Each bracket is refined by Brent to XTOL in s (|F| is then at the integrator's error).
Missed: two roots closer together than one cell with no extremum of F detected between scan points (two
extrema in one cell), which only happens within a cell width of a fold.

Per root one orbit with the variational equation gives the amplitude max |alpha| (the integrator's peak
tracking), the return error and the monodromy, whose eigenvalues are the two Floquet multipliers. Stable:
both on the unit circle within MULTIPLIER_TOL. Roots with max |alpha| >= pi / 2 are counted, not listed: they
cross the horizontal attitude and are not librations about the nominal one.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from core._types import ComplexArray
from core.eccentric.pitch import (
    DEGENERATE_SLOPE,
    MULTIPLIER_TOL,
    NEUTRAL_TOL,
    RTOL,
    STATUS_OK,
    PeriodicPitch,
    _orbit_of,
    _residual,
    check_eccentricity,
    check_kz,
    on_unit_circle,
    periodic_pitch,
    sort_multipliers,
)
from core.errors import InputError

SCAN_POINTS = 161
"""Evenly spaced alpha'(0) of the scan (count). At the issue's Kz = 0.4, e = 0.05 the range is 3.6 rad/rad wide,
a cell 0.023 rad/rad. Measured: 4001 points find the same roots and rotations on Kz = -1, -0.9, ..., 1 x
e = 0, 0.01, 0.05, 0.1, 0.2, 0.3; a pair 0.004 apart by a fold is found (tests/core)."""
SCAN_PAD = 1e-3
"""The scanned range is the proven one widened on each side by SCAN_PAD times its width (at least 1 rad/rad), so
no root sits on an end."""
XTOL = 1e-13
"""Brent stops when the bracket in alpha'(0) is below XTOL (1 + |s|) (rad/rad): F(s) then is at the integrator's
error (RTOL about 1e-13 rad)."""
SAME_ROOT_TOL = 1e-8
"""Two roots, or a root and the continued branch, are one when their alpha'(0) differ by <= SAME_ROOT_TOL (1 + |s|)
(rad/rad): far above the refinement's accuracy, far below a scan cell."""
LIBRATION_LIMIT_RAD = 0.5 * math.pi
"""Librations about the nominal attitude keep |alpha| < pi / 2 (rad): beyond, the body passes the horizontal."""


def slope_range(kz: float, eccentricity: float) -> tuple[float, float]:
    """The interval of alpha'(0) (rad/rad) that holds every odd 2 pi-periodic solution (module docstring)."""
    e = eccentricity
    j = math.pi / (1.0 - e * e) ** 1.5
    b = 1.5 * abs(kz) * (math.pi * j + 2.0 * e / (1.0 - e * e))
    scale = j * (1.0 + e) ** 2
    return (math.pi - b) / scale - 1.0, (math.pi + b) / scale - 1.0


@dataclass(frozen=True)
class OddLibration:
    """One odd 2 pi-periodic pitch libration (alpha(0) = 0 at perigee).

    Attributes
    ----------
    alpha_dot0 : float  alpha'(0) = d alpha / d nu at perigee (rad/rad).
    amplitude_rad : float  max |alpha| over the orbit (rad), < pi / 2.
    periodicity_error_rad : float  max(|alpha(2 pi)|, |alpha'(2 pi) - alpha'(0)|) of one orbit (rad, rad/rad).
    monodromy : (2, 2) array  State-transition matrix of the pitch deviation (d, d') over one orbit.
    multipliers : (2,) complex array  Its eigenvalues, the Floquet multipliers (sorted by modulus).
    stable : bool  Both on the unit circle within MULTIPLIER_TOL.
    neutral : bool  A double multiplier at +1 or -1 (| |tr M| - 2 | <= NEUTRAL_TOL): a boundary, not a verdict.
    continued_from_circular : bool  The branch core.eccentric.pitch.periodic_pitch continues from e = 0.
    """

    alpha_dot0: float
    amplitude_rad: float
    periodicity_error_rad: float
    monodromy: np.ndarray
    multipliers: ComplexArray
    stable: bool
    neutral: bool
    continued_from_circular: bool


@dataclass(frozen=True)
class OddLibrations:
    """Every odd periodic libration found at (Kz, e), and what the search cost.

    Attributes
    ----------
    kz, eccentricity : float  (dimensionless).
    librations : tuple of OddLibration  Sorted by alpha'(0).
    rotations_count : int  Odd periodic solutions found with max |alpha| >= pi / 2 (not listed).
    continued_found : bool  Whether the branch continued from the circular orbit reaches this e.
    resonant : bool  No branch starts at e = 0: 3 Kz = m^2, dF/ds = sin(pi sqrt(3 Kz)) / sqrt(3 Kz) = 0 at s = 0
        (|dF/ds| < DEGENERATE_SLOPE, the continuation's own test); False when the branch is found or folds.
    slope_range : (float, float)  The alpha'(0) interval scanned (rad/rad), the proven one padded.
    scan_points : int  Points of the scan (count).
    half_orbit_integrations : int  Shots from nu = 0 to pi: scan, extrema and Brent (count).
    orbit_integrations : int  Orbits with the monodromy, one per root (count).
    integrator_steps : int  DOP853 steps of all of them, the continuation included (count).
    """

    kz: float
    eccentricity: float
    librations: tuple[OddLibration, ...]
    rotations_count: int
    continued_found: bool
    resonant: bool
    slope_range: tuple[float, float]
    scan_points: int
    half_orbit_integrations: int
    orbit_integrations: int
    integrator_steps: int

    @property
    def continued(self) -> OddLibration | None:
        """The libration continued from the circular orbit, None when that branch does not reach this e."""
        return next((lib for lib in self.librations if lib.continued_from_circular), None)

    def summary(self) -> str:
        """The result in plain words (amplitudes in degrees)."""
        n = len(self.librations)
        head = f"{n or 'No'} odd periodic libration{'' if n == 1 else 's'} at Kz = {self.kz:.4g}, e = " \
               f"{self.eccentricity:.4g}"
        if n == 0:
            head += f" with alpha_z'(0) in [{self.slope_range[0]:.3g}, {self.slope_range[1]:.3g}] rad/rad, the range " \
                    "that holds every odd periodic solution"
        parts = []
        for lib in self.librations:
            verdict = "neutral (a stability boundary)" if lib.neutral else ("stable" if lib.stable else "unstable")
            largest = float(np.max(np.abs(lib.multipliers)))
            words = f"{verdict} of amplitude {math.degrees(lib.amplitude_rad):.3g} deg"
            if not lib.stable:
                words += f" (largest |multiplier| {largest:.4g})"
            if lib.continued_from_circular:
                words += ", the branch continued from the circular orbit"
            parts.append(words)
        text = head + (": " + "; ".join(parts) if parts else "") + "."
        if not self.continued_found:
            others = ("." if n == 0 else ": the libration above is another branch." if n == 1
                      else ": the librations above are other branches.")
            why = "at the resonance 3 Kz = 1 no branch starts" if self.resonant else "past its fold"
            text += f" The branch continued from the circular orbit does not reach e = {self.eccentricity:.4g} " \
                    f"({why})" + others
        if self.rotations_count:
            one = self.rotations_count == 1
            text += f" {self.rotations_count} further odd periodic motion{'' if one else 's'} reach" \
                    f"{'es' if one else ''} |alpha_z| >= 90 deg (not librations about the nominal attitude)."
        return text


class _Shots:
    """F(s) = alpha(pi; s) and dF/ds by the compiled half-orbit shot, counted."""

    def __init__(self, kz: float, e: float, rtol: float):
        self.p = np.array([kz, e, 0.0, 0.0])
        self.rtol = rtol
        self.count = 0
        self.steps = 0

    def __call__(self, s: float) -> tuple[float, float]:
        status, r, dr, steps = _residual(self.p, float(s), self.rtol)
        self.count += 1
        self.steps += int(steps)
        if status != STATUS_OK:
            return math.nan, math.nan
        return float(r), float(dr)


def _brackets(shots: _Shots, s: np.ndarray, f: np.ndarray, d: np.ndarray) -> tuple[list[float], list[tuple]]:
    """Exact zeros of the scan, and brackets (a, b) of sign changes of F (module docstring)."""
    exact: list[float] = [float(x) for x, fx in zip(s, f, strict=True) if fx == 0.0]
    out: list[tuple] = []
    for i in range(s.size - 1):
        a, b, fa, fb, da, db = s[i], s[i + 1], f[i], f[i + 1], d[i], d[i + 1]
        if not all(math.isfinite(v) for v in (fa, fb, da, db)) or fa == 0.0 or fb == 0.0:
            continue
        if fa * fb < 0.0:
            out.append((a, b))
        elif da * db < 0.0:  # an extremum of F inside: two roots if F changes sign there
            sm = brentq(lambda x: shots(x)[1], a, b, xtol=XTOL * (1.0 + abs(a)))
            fm = shots(sm)[0]
            if fm == 0.0:
                exact.append(float(sm))
            elif math.isfinite(fm) and fm * fa < 0.0:
                out.extend([(a, sm), (sm, b)])
    return exact, out


def odd_librations(kz: float, eccentricity: float, continued: PeriodicPitch | None = None,
                   scan_points: int = SCAN_POINTS, rtol: float = RTOL) -> OddLibrations:
    """Every odd 2 pi-periodic pitch libration at (Kz, e), each with its Floquet verdict (module docstring).

    Parameters
    ----------
    kz : float  Kz = (Iy - Ix) / Iz (dimensionless), in [-1, 1].
    eccentricity : float  e in [0, 1).
    continued : PeriodicPitch or None  The planar periodic_pitch(kz, eccentricity) if already computed (it flags
        which libration is the branch continued from e = 0); computed here when None.
    scan_points : int  Points of the scan in alpha'(0) (count), >= 3.
    rtol : float  Integrator tolerance (rad).
    """
    kz = check_kz(kz)
    e = check_eccentricity(eccentricity)
    if scan_points < 3:
        raise InputError(f"scan_points must be at least 3, found {scan_points}")
    if continued is None:
        continued = periodic_pitch(kz, e, rtol=rtol)
    elif (continued.kz, continued.eccentricity) != (kz, e):
        raise InputError(f"the continued solution is for Kz = {continued.kz:g}, e = {continued.eccentricity:g}; "
                         f"expected Kz = {kz:g}, e = {e:g}")
    lo, hi = slope_range(kz, e)
    pad = SCAN_PAD * max(hi - lo, 1.0)  # Kz = 0: the range is one point, s = (1 - e^2)^(3/2) / (1 + e)^2 - 1
    lo, hi = lo - pad, hi + pad
    shots = _Shots(kz, e, rtol)
    s = np.linspace(lo, hi, scan_points)
    fd = np.array([shots(x) for x in s])
    exact, brackets = _brackets(shots, s, fd[:, 0], fd[:, 1])
    roots = exact + [brentq(lambda x: shots(x)[0], a, b, xtol=XTOL * (1.0 + abs(a)), rtol=4 * np.finfo(float).eps)
                     for a, b in brackets]
    if continued.found and not any(_same(r, continued.alpha_dot0) for r in roots):
        roots.append(continued.alpha_dot0)  # a verified root the scan missed (a pair within one cell)
    unique: list[float] = []
    for r in sorted(roots):
        if not unique or not _same(r, unique[-1]):
            unique.append(r)
    librations = []
    rotations = 0
    orbit_steps = 0
    for r in unique:
        status, y, peak, steps = _orbit_of(shots.p, r, 2, rtol)
        orbit_steps += int(steps)
        if status != STATUS_OK:
            continue
        if peak >= LIBRATION_LIMIT_RAD:
            rotations += 1
            continue
        mono = np.array(y[2:6]).reshape(2, 2)
        mult = sort_multipliers(np.linalg.eigvals(mono))
        librations.append(OddLibration(
            alpha_dot0=float(r), amplitude_rad=float(peak),
            periodicity_error_rad=float(max(abs(y[0]), abs(y[1] - r))), monodromy=mono, multipliers=mult,
            stable=on_unit_circle(mult, MULTIPLIER_TOL),
            neutral=bool(abs(abs(float(np.trace(mono))) - 2.0) <= NEUTRAL_TOL),
            continued_from_circular=bool(continued.found and _same(r, continued.alpha_dot0)),
        ))
    resonant = False
    if not continued.found:  # why not: the continuation's test at e = 0 (one shot along alpha = 0)
        _, _, dr0, steps = _residual(np.array([kz, 0.0, 0.0, 0.0]), 0.0, rtol)
        shots.count += 1
        shots.steps += int(steps)
        resonant = bool(abs(dr0) < DEGENERATE_SLOPE)
    return OddLibrations(
        kz=kz, eccentricity=e, librations=tuple(librations), rotations_count=rotations,
        continued_found=bool(continued.found), resonant=resonant, slope_range=(float(lo), float(hi)),
        scan_points=int(scan_points),
        half_orbit_integrations=shots.count, orbit_integrations=len(unique),
        integrator_steps=shots.steps + orbit_steps + int(continued.integrator_steps),
    )


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= SAME_ROOT_TOL * (1.0 + abs(b))
