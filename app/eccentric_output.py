"""The eccentric linear model's answer, shared by POST /v1/eccentric/linear-model and POST /v1/linear-model on an
eccentric orbit (core.eccentric.linear.linear_model_eccentric), and the Floquet multipliers' JSON form."""

import numpy as np
from starlette.responses import Response

from core.eccentric.linear import STATE_NAMES, STATE_UNITS, linear_model_eccentric
from core.eccentric.pitch import BRANCH, on_unit_circle
from core.errors import InputError

from .responses import json_response
from .schemas.inertia import InertiaOut
from .schemas.orbit import OrbitOut
from .schemas.results import CONVENTIONS

STATE_EQUATION = (
    "x' = A(nu) x, ' = d/dnu: k u'' + 2 k' u' = -(Kx k w^2 + 3 Kx s^2) u - 3 (Kz + Kx) s c v + (1 - Kx) k w v'; "
    "k v'' + 2 k' v' = 3 (Kz - Ky) s c u - (Ky k w^2 + 3 Ky c^2) v - (1 - Ky) k w u'; "
    "k d'' + 2 k' d' = -3 Kz cos(2 alpha) d; k = 1 + e cos nu, k' = -e sin nu, s, c = sin, cos of the periodic "
    "pitch alpha(nu), w = 1 + alpha' (core.eccentric.linear)"
)


def multipliers_fields(values) -> list[dict]:
    """Complex multipliers as [{"re", "im"}] (0.0, not -0.0)."""
    return [{"re": float(z.real) + 0.0, "im": float(z.imag) + 0.0} for z in np.asarray(values, dtype=complex)]


def eccentric_linear_model_response(req, principal, orbit, samples: int = 13) -> Response:
    """A(nu) sampled over one orbit, the monodromy and its multipliers (core.eccentric.linear), as JSON."""
    if req.model != "gravity_gradient":
        raise InputError(f"the eccentric linear model includes the GG torque: expected model gravity_gradient, "
                         f"found {req.model!r}")
    lm = linear_model_eccentric(principal.moments_kg_m2, orbit.eccentricity, samples)
    kx, ky, kz = lm.k
    return json_response({
        "conventions": CONVENTIONS,
        "model": "eccentric_periodic_pitch",
        "inertia": InertiaOut.from_core(principal, req.inertia_kg_m2).model_dump(mode="json"),
        "orbit": OrbitOut.from_core(orbit).model_dump(mode="json"),
        "k": {"kx": kx, "ky": ky, "kz": kz},
        "branch": BRANCH,
        "state_names": list(STATE_NAMES),
        "state_units": list(STATE_UNITS),
        "state_equation": STATE_EQUATION,
        "true_anomaly_rad": lm.nu_rad,
        "reference_alpha_z_rad": lm.alpha_rad,
        "state_matrices": np.ascontiguousarray(lm.state_matrices),
        "monodromy": np.ascontiguousarray(lm.monodromy),
        "floquet_multipliers": multipliers_fields(lm.multipliers),
        "stable": on_unit_circle(lm.multipliers),
    })
