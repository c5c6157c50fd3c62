"""Inputs of a Monte Carlo or grid sweep: distributions, and their reproducible draws.

A sweep varies up to nine quantities: the principal moments Ix, Iy, Iz (kg m^2), the initial
1-2-3 angles alpha_x, alpha_y, alpha_z (rad) and their rates alpha_dot_x.. (rad/s); or, in
place of the moments, the six terms of an inertia tensor (TENSOR_QUANTITIES). Each is fixed,
normal, uniform, or a grid of values. Grid quantities form a Cartesian product and
every grid point gets ``runs_per_point`` random draws of the others.

Reproducibility: every draw comes from one numpy Generator seeded with ``seed`` and consumed
in a fixed order (quantity by quantity, all runs at once), before any work is cut into
chunks. So the inputs, and hence the results, do not depend on the number of workers or the
chunk size.
"""

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from itertools import product
from typing import Any

import numpy as np
import numpy.typing as npt

from core._types import BoolArray, FloatArray
from core._validate import finite_array, finite_float
from core.errors import InputError
from core.gyrostat.model import RateDamper, SphericalDamper, rate_damper, spherical_damper

QUANTITIES = (
    "inertia_x", "inertia_y", "inertia_z",
    "alpha_x", "alpha_y", "alpha_z",
    "alpha_dot_x", "alpha_dot_y", "alpha_dot_z",
)
"""Sweep quantities in column order; units kg m^2, rad, rad/s (SI inside the core)."""

TENSOR_QUANTITIES = (
    "inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz",
) + QUANTITIES[3:]
"""Column order when the inertia varies as tensor terms (kg m^2) in some given axes; the
principal moments of each drawn tensor are then that run's moments (core.sweep.runs)."""

GYROSTAT_QUANTITIES = ("wheel_x", "wheel_y", "wheel_z", "damper_coefficient")
"""Columns appended to either layout when a sweep has a wheel or a damper: the wheel
momentum in body axes (N m s) and the damper coefficient (N m s): the spherical damper's c, or
the rate damper's largest coefficient, the others keeping their given ratios to it. Sweeps
without a wheel or damper do not have them, so their tables keep the plain columns only."""

MAGNET_MOMENT = "magnet_moment"
"""Column of a sweep that varies the magnet's dipole magnitude (A m^2), its direction kept."""
ROD_PARAMETERS = ("volume", "coercivity", "remanence", "saturation")
"""A rod's parameters a sweep may vary: volume (m^3), apparent Hc (A/m), Br (T), Bs (T); their columns are
rod_<k>_<parameter> (k from 1, the rod's place in the magnetics). Magnetic columns come after every other
layout's, only for the parameters that vary, so a sweep that varies none keeps its columns and its draws."""
_MAGNETIC = re.compile(r"rod_([1-9][0-9]*)_(" + "|".join(ROD_PARAMETERS) + ")")

KINDS = ("fixed", "normal", "uniform", "grid")


def rod_quantity(k: int, parameter: str) -> str:
    """The column of rod k's (from 1) parameter (one of ROD_PARAMETERS)."""
    return f"rod_{int(k)}_{parameter}"


def is_magnetic_quantity(name: str) -> bool:
    """A magnet moment or rod parameter column (MAGNET_MOMENT, rod_<k>_<parameter>)."""
    return name == MAGNET_MOMENT or _MAGNETIC.fullmatch(name) is not None


def magnetics_with_values(template: Any, names: Sequence[str], values: npt.ArrayLike) -> Any:
    """A run's core.magnetics.Magnetics: the sweep's, with the drawn magnet magnitude (A m^2) and rod
    parameters (SI) of ``names`` set (each rod checked by core.magnetics.rods.hysteresis_rod; its axis kept).

    Raises InputError, naming the rod, for a draw no rod can have (a negative volume, Br >= Bs, ...)."""
    from core.magnetics.rods import hysteresis_rod

    v = np.asarray(values, dtype=float)
    magnet = template.magnet_a_m2
    changed: dict[int, dict[str, float]] = {}
    for name, value in zip(names, v, strict=True):
        if name == MAGNET_MOMENT:
            size = float(np.linalg.norm(magnet))
            if not value >= 0.0:
                raise InputError(f"magnet_moment_a_m2 must be >= 0, found {value:g}")
            if not size > 0.0:
                raise InputError("magnet_moment_a_m2 scales the magnet: expected a nonzero magnet_a_m2, found zero")
            magnet = magnet * (value / size)
            continue
        match = _MAGNETIC.fullmatch(name)
        if match is None:
            raise InputError(f"{name!r} is not a magnet or rod column (magnet_moment, rod_<k>_<parameter>)")
        k = int(match.group(1))
        if k > len(template.rods):
            raise InputError(f"{name}: the magnetics has {len(template.rods)} rods, found rod {k}")
        changed.setdefault(k - 1, {})[match.group(2)] = float(value)
    rods = list(template.rods)
    for i, new in changed.items():
        r = rods[i]
        p = {"volume": r.volume_m3, "coercivity": r.coercivity_a_m, "remanence": r.remanence_t,
             "saturation": r.saturation_t} | new
        try:
            checked = hysteresis_rod(r.axis, p["volume"], p["coercivity"], p["remanence"], p["saturation"])
        except InputError as exc:
            raise InputError(f"rod {i + 1}: {exc}") from None
        rods[i] = replace(checked, axis=r.axis)
    return replace(template, magnet_a_m2=magnet, rods=tuple(rods))


@dataclass(frozen=True)
class Distribution:
    """One quantity's distribution (SI units).

    kind : 'fixed' (value), 'normal' (mean, std), 'uniform' (low, high), 'grid' (values).
    """

    kind: str
    value: float = 0.0
    mean: float = 0.0
    std: float = 0.0
    low: float = 0.0
    high: float = 0.0
    values: tuple = ()

    def check(self, name: str) -> "Distribution":
        if self.kind not in KINDS:
            raise InputError(f"{name}: distribution kind must be one of {', '.join(KINDS)}; found {self.kind!r}")
        if self.kind == "fixed":
            finite_float(self.value, f"{name} value")
        elif self.kind == "normal":
            finite_float(self.mean, f"{name} mean")
            if not finite_float(self.std, f"{name} std") >= 0:
                raise InputError(f"{name}: std must be >= 0, found {self.std:g}")
        elif self.kind == "uniform":
            lo, hi = finite_float(self.low, f"{name} low"), finite_float(self.high, f"{name} high")
            if not lo <= hi:
                raise InputError(f"{name}: uniform needs low <= high, found low = {lo:g} > high = {hi:g}")
        else:
            v = finite_array(self.values, f"{name} values")
            if v.ndim != 1 or v.size == 0:
                raise InputError(f"{name}: a grid needs at least one value, found {v.size}")
        return self


def fixed(value: float) -> Distribution:
    return Distribution("fixed", value=float(value))


def grid_size(distributions: Mapping[str, Distribution]) -> int:
    """Number of grid points: the product of the grid quantities' value counts (1 if none)."""
    size = 1
    for d in distributions.values():
        if d.kind == "grid":
            size *= len(d.values)
    return size


def draw_inputs(distributions: Mapping[str, Distribution], runs_per_point: int, seed: int,
                quantities: Sequence[str] = QUANTITIES) -> FloatArray:
    """All runs' inputs as an (N, Q) array in ``quantities`` order (SI units).

    Parameters
    ----------
    distributions : dict name -> Distribution; names from ``quantities``, missing ones are 0
        (angles and rates) and must be given for the inertia terms.
    runs_per_point : int  Random draws per grid point (the run count when there is no grid).
    seed : int  Seed of the single generator all draws come from.
    quantities : QUANTITIES (principal moments, (N, 9)) or TENSOR_QUANTITIES (tensor terms, (N, 12)),
        either followed by GYROSTAT_QUANTITIES (4 more columns, 0 when not given), then any magnet and rod
        columns (MAGNET_MOMENT, rod_quantity(k, p); these need a distribution, as the inertia terms do).
    """
    quantities = tuple(quantities)
    layout = tuple(q for q in quantities if not is_magnetic_quantity(q))
    magnetic = quantities[len(layout):]
    base = layout[:len(layout) - len(GYROSTAT_QUANTITIES)]
    if layout not in (QUANTITIES, TENSOR_QUANTITIES) and not (
            base in (QUANTITIES, TENSOR_QUANTITIES) and layout[len(base):] == GYROSTAT_QUANTITIES) or (
            not all(map(is_magnetic_quantity, magnetic)) or len(set(magnetic)) != len(magnetic)):
        raise InputError("quantities must be QUANTITIES or TENSOR_QUANTITIES, optionally followed by "
                         "GYROSTAT_QUANTITIES, then distinct magnet and rod columns "
                         "(magnet_moment, rod_<k>_<parameter>)")
    unknown = set(distributions) - set(quantities)
    if unknown:
        raise InputError(f"unknown sweep quantities {sorted(unknown)}; expected some of {', '.join(quantities)}")
    for name in quantities:
        if (name.startswith("inertia_") or is_magnetic_quantity(name)) and name not in distributions:
            raise InputError(f"{name} needs a value or a distribution")
    if isinstance(runs_per_point, bool) or not isinstance(runs_per_point, (int, np.integer)) or runs_per_point < 1:
        raise InputError(f"runs must be an integer >= 1, found {runs_per_point!r}")
    dists = {name: distributions.get(name, fixed(0.0)).check(name) for name in quantities}
    grid_names = [n for n in quantities if dists[n].kind == "grid"]
    points = list(product(*[dists[n].values for n in grid_names])) or [()]
    total = len(points) * int(runs_per_point)
    rng = np.random.default_rng(int(seed))
    out = np.empty((total, len(quantities)))
    grid_block = np.repeat(np.array(points, dtype=float).reshape(len(points), -1), runs_per_point, axis=0)
    for j, name in enumerate(quantities):
        d = dists[name]
        if d.kind == "fixed":
            out[:, j] = d.value
        elif d.kind == "normal":
            out[:, j] = rng.normal(d.mean, d.std, total)
        elif d.kind == "uniform":
            out[:, j] = rng.uniform(d.low, d.high, total)
        else:
            out[:, j] = grid_block[:, grid_names.index(name)]
    return out


def physical_rows(moments: npt.ArrayLike) -> BoolArray:
    """Boolean mask of rows of (N, 3) moments that are finite, positive and obey the triangle
    inequalities (same rule and slack as core.body.inertia.check_triangle)."""
    from core.body.inertia import TRIANGLE_RTOL

    m = np.asarray(moments, dtype=float)
    ok = np.all(np.isfinite(m), axis=1) & np.all(m > 0, axis=1)
    s = m.sum(axis=1) * TRIANGLE_RTOL
    for i in range(3):
        ok &= m[:, i] + m[:, (i + 1) % 3] >= m[:, (i + 2) % 3] - s
    return ok


def damper_with_coefficient(template: Any, coefficient: float) -> Any:
    """The sweep's damper with its coefficient set (N m s): the sphere's c, or the rate damper's
    largest coefficient with the others in their given ratios (all scaled alike; a rate damper
    given with all coefficients zero gets the coefficient on every axis)."""
    if template is None:
        return None
    if isinstance(template, SphericalDamper):
        return spherical_damper(template.inertia_kg_m2, coefficient)
    d = np.asarray(template.coefficients_n_m_s, dtype=float)
    top = float(np.max(d))
    return rate_damper(d * (coefficient / top) if top > 0.0 else np.full(3, coefficient))


def nominal_coefficient(template: Any) -> float:
    """The damper_coefficient column's nominal value for a damper (N m s; 0 without one)."""
    if isinstance(template, SphericalDamper):
        return float(template.coefficient_n_m_s)
    if isinstance(template, RateDamper):
        return float(np.max(template.coefficients_n_m_s))
    return 0.0
