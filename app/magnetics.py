"""The magnetics requests in core terms: the rod model, the traced loop, the magnet and rods in the simulator,
and the settling time of a history (the one module of app/ that calls core.magnetics)."""

import numpy as np

from core.magnetics.rods import HysteresisRod, MaterialValues, hysteresis_loop, hysteresis_rod, rod_from_material

from .schemas.magnetics import HysteresisLoopRequest, RodParametersIn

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
