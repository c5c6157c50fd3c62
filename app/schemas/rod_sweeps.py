"""/v1/sweeps over the magnet and the rods: the distributions' checks and their core form (SI units).

A sweep may vary the magnet's dipole magnitude (distributions.magnet_moment_a_m2, the direction kept) and each
rod's volume_m3, coercivity_a_m, remanence_t and saturation_t (distributions.rods, one entry per rod of
magnetics.rods in its order). Each varied parameter is a column of the run table (magnet_moment_a_m2,
rod_<k>_volume_m3, ...; core.sweep.inputs names them magnet_moment, rod_<k>_volume, ...), after every other.
A draw no rod can have (a negative volume, Br at or above Bs) is that run's error, as a drawn inertia that
breaks the triangle inequality is.
"""

import math

from core.sweep.inputs import MAGNET_MOMENT, Distribution, rod_quantity

MAGNETIC_KEYS = ("magnet_moment_a_m2", "rods")
"""The distributions' keys that vary the magnetics (not a column of the plain layouts)."""
ROD_KEYS = {"volume_m3": "volume", "coercivity_a_m": "coercivity", "remanence_t": "remanence",
            "saturation_t": "saturation"}
"""A rod distribution's keys -> core.sweep.inputs.ROD_PARAMETERS."""
LOOP_KEYS = ("coercivity_a_m", "remanence_t", "saturation_t")


def _varied(rod) -> dict:
    return {key: d for key in ROD_KEYS if (d := getattr(rod, key)) is not None}


def check_magnetic_distributions(distributions, magnetics) -> None:
    """Refuse (ValueError, a 422) what no run can do: vary a magnet or rods the sweep does not have, or the loop of
    a rod given by material values (its apparent loop follows from the material's and its shape)."""
    rods = distributions.rods or []
    if distributions.magnet_moment_a_m2 is not None:
        magnet = [0.0] if magnetics is None else magnetics.magnet_a_m2
        if not any(v != 0.0 for v in magnet):
            raise ValueError("distributions vary magnet_moment_a_m2, the magnet's magnitude along its direction: "
                             "expected magnetics with a magnet (magnet_a_m2 not zero), found none")
    if not any(_varied(r) for r in rods):
        return
    have = 0 if magnetics is None else len(magnetics.rods)
    if len(rods) > have:
        raise ValueError(f"distributions.rods lists {len(rods)} rods: expected at most the {have} of magnetics.rods")
    for k, (r, rod) in enumerate(zip(rods, magnetics.rods, strict=False), start=1):
        loop = [key for key in _varied(r) if key in LOOP_KEYS]
        if loop and rod.parameters == "material":
            raise ValueError(f"distributions.rods[{k - 1}] varies {', '.join(loop)} of rod {k}, given by material "
                             "values: expected apparent values to vary its loop (vary volume_m3 only)")


def magnetic_distributions(distributions, magnetics) -> dict[str, Distribution]:
    """core.sweep.inputs name -> Distribution of the varied magnet and rod parameters (SI units), in column order:
    the magnet, then rod by rod, each in core.sweep.inputs.ROD_PARAMETERS order."""
    out = {}
    if distributions.magnet_moment_a_m2 is not None:
        nominal = math.sqrt(sum(v * v for v in magnetics.magnet_a_m2))
        out[MAGNET_MOMENT] = distributions.magnet_moment_a_m2.to_core(nominal)
    for k, r in enumerate(distributions.rods or [], start=1):
        rod = magnetics.rods[k - 1] if _varied(r) else None
        for key, d in _varied(r).items():
            out[rod_quantity(k, ROD_KEYS[key])] = d.to_core(float(getattr(rod, key)))
    return out
