"""The magnetics requests in core terms: the rod model, the traced loop, the magnet and rods in the simulator,
and the settling time of a history (the one module of app/ that calls core.magnetics)."""

import math

import numpy as np

from core.body.body_axes import vectors_to_principal
from core.magnetics.field import FieldModel, magnetic_field
from core.magnetics.rods import HysteresisRod, MaterialValues, hysteresis_loop, hysteresis_rod, rod_from_material
from core.magnetics.settling import settling
from core.magnetics.simulation import Magnetics, magnetics

from .schemas.magnetics import HysteresisLoopRequest, MagneticFieldIn, MagneticsIn, RodParametersIn

LOOP_AXIS = (1.0, 0.0, 0.0)
"""The axis of a rod traced on its own: the loop does not depend on it."""


def core_rod(parameters: RodParametersIn, axis=LOOP_AXIS, volume_m3: float = 0.0) -> HysteresisRod:
    """The rod core integrates, from the request's loop parameters: apparent values as they are, material ones
    made apparent through the rod's demagnetising factor (core.magnetics.rods.apparent_from_material)."""
    p = parameters
    if p.parameters == "material":
        material = MaterialValues(p.coercivity_a_m, p.remanence_t, p.saturation_t)
        return rod_from_material(axis, material, p.length_m, p.diameter_m, volume_m3)
    return hysteresis_rod(axis, volume_m3, p.coercivity_a_m, p.remanence_t, p.saturation_t)


def traced_loop(req: HysteresisLoopRequest) -> dict:
    """The /v1/magnetics/hysteresis-loop answer as plain dicts around numpy columns (serialised by orjson)."""
    rod = core_rod(req.rod)
    loop = hysteresis_loop(rod, req.h_max_a_m, req.samples)
    area = float(loop.loop_area_j_m3)
    return {
        "rod": req.rod.model_dump(mode="json", exclude_none=True),
        "coercivity_a_m": float(rod.coercivity_a_m), "remanence_t": float(rod.remanence_t),
        "saturation_t": float(rod.saturation_t), "h_max_a_m": float(req.h_max_a_m), "samples": int(req.samples),
        "h_a_m": np.ascontiguousarray(loop.h_a_m, dtype=float),
        "b_descending_t": np.ascontiguousarray(loop.b_descending_t, dtype=float),
        "b_ascending_t": np.ascontiguousarray(loop.b_ascending_t, dtype=float),
        "loop_area_j_m3": area, "limiting_area_j_m3": float(loop.limiting_area_j_m3),
        "loop_energy_j": None if req.volume_m3 is None else area * req.volume_m3,
    }


def core_magnetics(block: MagneticsIn | None, dcm_body_from_given=None, always: bool = False) -> Magnetics | None:
    """The block as core.magnetics.simulation.Magnetics, its vectors in principal axes (turned from the given
    axes when dcm_body_from_given is given); None when absent or when it exerts no torque (no magnet, no rod
    volume), so that the run is exactly the one without it, unless always (a sweep that draws the rods' volumes)."""
    if block is None or not (block.active() or always):
        return None

    def principal(v):
        v = np.asarray(v, dtype=float)
        return v if dcm_body_from_given is None else vectors_to_principal(v, dcm_body_from_given)

    rods = [core_rod(r, principal(r.axis), r.volume_m3) for r in block.rods]
    return magnetics(core_field(block), principal(block.magnet_a_m2), rods)


def design_magnetics(block: MagneticsIn | None, orbit) -> tuple[Magnetics | None, object]:
    """/v1/design/optimize's magnetics block as (core.magnetics.simulation.Magnetics, body = principal axes, each
    rod with its volume; the permanent magnet as the magnetic_dipole disturbance of the same field, for the
    pointing budget, or None without a magnet); (None, None) without the block. Kept even when it exerts no torque:
    a block makes the settling time the nonlinear run's, and the rod_volume_m3 variable gives the rods volume."""
    if block is None:
        return None, None
    from .schemas.disturbances import MagneticDipoleIn

    magnet = None
    if any(v != 0.0 for v in block.magnet_a_m2):
        fields = {k: getattr(block, k) for k in MagneticFieldIn.model_fields}
        magnet = MagneticDipoleIn(kind="magnetic_dipole", dipole_a_m2=list(block.magnet_a_m2), **fields).to_core(
            orbit, "magnet")
    return core_magnetics(block, always=True), magnet


def magnetics_spec(block: MagneticsIn, rod_volume_m3: float | None) -> dict:
    """The block as /v1/simulate's magnetics takes it (the masses left out), every rod's volume_m3 rod_volume_m3
    (m^3) unless None: a front point's design, to simulate again."""
    spec = block.model_dump(mode="json", exclude_none=True, exclude={"rod_density_kg_m3", "magnet_mass_kg"})
    if rod_volume_m3 is not None:
        for rod in spec["rods"]:
            rod["volume_m3"] = float(rod_volume_m3)
    return spec


def core_field(block: MagneticFieldIn) -> FieldModel:
    """The field along the orbit as core.magnetics.field takes it (SI units)."""
    p = block.field_si()
    return magnetic_field(p["field"], inclination_rad=p["inclination_rad"], raan_rad=p["raan_rad"],
                          arg_latitude0_rad=p["arg_latitude0_rad"], field_t=p["field_t"],
                          axis_longitude_rad=p["axis_longitude_rad"], epoch=p["epoch"])


def magnetics_out(block: MagneticsIn, spec: Magnetics, columns) -> dict:
    """The answer's magnetics echo: the field model, the magnet and each rod as simulated (its apparent loop),
    vectors in the request's body axes, and the series columns magnetics added."""
    return {
        "field": block.field, "magnet_a_m2": [float(v) for v in block.magnet_a_m2],
        "rods": [{"axis": [float(v) for v in r.axis], "volume_m3": float(r.volume_m3),
                  "coercivity_a_m": float(c.coercivity_a_m), "remanence_t": float(c.remanence_t),
                  "saturation_t": float(c.saturation_t)} for r, c in zip(block.rods, spec.rods, strict=True)],
        "columns": [name for name in columns if name.startswith(("field_body_", "rod_"))],
    }



def settling_out(req, inputs, history) -> dict:
    """The answer's settling: when the angle (to the field, or the rotation from LVLH) came within angle_deg
    for good (core.magnetics.settling), in the request's body axes."""
    s = req.settling
    axis = s.settling_axis(req.magnetics)
    result = settling(history, math.radians(s.angle_deg), s.reference, axis)
    t = result.settling_time_s
    angle = result.angle_rad
    return {"reference": s.reference, "angle_deg": s.angle_deg, "axis": axis, "settled": result.settled,
            "settling_time_s": t, "settling_time_days": None if t is None else t / 86400.0,
            "settling_time_orbits": None if t is None else t / inputs.orbit.period_s,
            "final_angle_deg": None if angle.size == 0 else math.degrees(float(angle[-1]))}
