"""Passive magnetic attitude control: hysteresis rods, a permanent magnet, the field along the orbit, settling.

rods: the Flatley-Henretty rod model, apparent and material values, the traced loop; field: aligned
and tilted dipoles and IGRF along a circular orbit, and the tables the compiled simulator reads;
simulation: the ``magnetics`` input of core.simulation.nonlinear and its output columns; settling: when the
pointing stays within an angle of the field line or of LVLH, and its probability over a sweep.
The compiled arithmetic is core.integrators.magnetics_rhs.
"""

from core.magnetics.field import FIELDS, FieldModel, FieldTable, field_lvlh, igrf_table, magnetic_field
from core.magnetics.rods import (
    HYMU80,
    HysteresisLoop,
    HysteresisRod,
    MaterialValues,
    apparent_from_material,
    demagnetising_factor,
    hysteresis_loop,
    hysteresis_rod,
    limiting_loop,
    rod_from_material,
)
from core.magnetics.settling import (
    SETTLING_TARGETS,
    Settling,
    metrics_from_history,
    pointing_angle,
    settling,
    settling_probability,
    settling_time_s,
)
from core.magnetics.simulation import Magnetics, MagneticsHistory, magnetics

__all__ = [
    "FIELDS", "HYMU80", "SETTLING_TARGETS", "FieldModel", "FieldTable", "HysteresisLoop", "HysteresisRod", "Magnetics",
    "MagneticsHistory", "MaterialValues", "Settling", "apparent_from_material", "demagnetising_factor", "field_lvlh",
    "hysteresis_loop", "hysteresis_rod", "igrf_table", "limiting_loop", "magnetic_field", "magnetics",
    "metrics_from_history", "pointing_angle", "rod_from_material", "settling", "settling_probability",
    "settling_time_s",
]
