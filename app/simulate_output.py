"""/v1/simulate's response: the history's columns (JSON or CSV) and everything echoed around them.

The one module that formats a simulation: the router parses (app.schemas.simulate), computes once
(app.simulation.run) and hands the history here.
"""

import numpy as np
from starlette.responses import Response

from core.attitude import conventions as attitude_conventions
from core.attitude.frames import a_123, dcm_from_quaternion

from .arrow_io import SUFFIX, TABLE_TYPES, table_bytes, table_from_columns
from .magnetics import magnetics_out, settling_out
from .responses import CSV, csv_response, dumps, json_response
from .schemas.attitude import AttitudeConvention
from .schemas.inertia import InertiaOut
from .schemas.orbit import OrbitOut
from .schemas.results import CONVENTIONS
from .simulation import SimulationInputs

UNITS = {
    "time_s": "s",
    **{f"alpha_{a}_rad": "rad" for a in "xyz"},
    **{f"alpha_dot_{a}_rad_s": "rad/s" for a in "xyz"},
    **{f"omega_{a}_rad_s": "rad/s" for a in "xyz"},
    **{f"torque_{a}_n_m": "N m" for a in "xyz"},
    "jacobi_j": "J",
}


def attitude_columns(convention: AttitudeConvention, alpha_rad, quaternion=None) -> dict:
    """Columns of a time history's attitude in a convention: names state frame, representation and unit.

    Built from the scalar-first quaternion of A_B/LVLH when given (the nonlinear model: exact, no
    Euler singularity on the way), else from the 1-2-3 angles.
    """
    f, rep = convention.canonical_frame, convention.representation
    a_bl = dcm_from_quaternion(quaternion) if quaternion is not None else a_123(alpha_rad)
    values = attitude_conventions.representation_from_dcm(a_bl @ attitude_conventions.frame_dcm(f).T, rep)
    prefix = f"{f}_{rep}"
    if rep.startswith("euler"):
        values = convention.from_si(values)
        names = [f"{prefix}_theta{k}_{convention.angle_unit}" for k in (1, 2, 3)]
    elif rep == "dcm":
        values = values.reshape(values.shape[0], 9)
        names = [f"{prefix}_a{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
    else:
        order = (0, 1, 2, 3) if rep == "quaternion_scalar_first" else (1, 2, 3, 0)
        names = [f"{prefix}_q{k}" for k in order]
    return {name: np.ascontiguousarray(values[:, i], dtype=float) for i, name in enumerate(names)}


def attitude_units(columns: dict) -> dict:
    return {name: ("deg" if name.endswith("_deg") else "rad" if name.endswith("_rad") else "dimensionless")
            for name in columns}


def series_columns(req, history) -> dict:
    """The usual columns of the history, then the attitude in req.attitude_output's convention (if any)."""
    columns = history.columns()
    if req.attitude_output is not None:
        columns.update(attitude_columns(req.attitude_output, history.alpha_rad, history.quaternion))
    return columns


def payload(req, inputs: SimulationInputs, history) -> dict:
    """The response as plain dicts around the history's numpy columns (serialised by orjson)."""
    columns = series_columns(req, history)
    initial = {"alpha_rad": [float(v) for v in inputs.alpha0_rad], "alpha_dot_rad_s": list(req.initial.alpha_dot_rad_s)}
    if inputs.body_axes == "given":  # echo the given axes' state; the principal one beside it
        initial = {"alpha_rad": [float(v) for v in req.initial.alpha()], "alpha_dot_rad_s": initial["alpha_dot_rad_s"],
                   "alpha_principal_rad": initial["alpha_rad"],
                   "alpha_dot_principal_rad_s": [float(v) for v in inputs.alpha_dot0_rad_s]}
    if req.initial.attitude is not None:
        initial["attitude"] = req.initial.attitude.out().model_dump(mode="json")
    units = {name: UNITS.get(name, "") for name in columns}
    magnetic = history.magnetics.columns() if getattr(history, "magnetics", None) is not None else {}
    units.update({name: "A/m" if name.endswith("_a_m") else "T" for name in magnetic})  # H, or B and the field
    extra = None
    if req.attitude_output is not None:
        added = attitude_units([n for n in columns if n not in UNITS and n not in magnetic])
        units.update(added)
        extra = {**req.attitude_output.echo(), "columns": list(added)}
    body = {
        "conventions": CONVENTIONS,
        "vectors_in": inputs.body_axes,
        "model": history.model,
        "torque": history.torque,
        "inertia": InertiaOut.from_core(inputs.principal, req.inertia_kg_m2).model_dump(mode="json"),
        "orbit": OrbitOut.from_core(inputs.orbit).model_dump(mode="json"),
        "initial": initial,
        "duration_s": float(inputs.duration_s),
        "duration_orbits": float(inputs.duration_s / inputs.orbit.period_s),
        "samples": int(len(columns["time_s"])),
        "success": bool(history.success),
        "status": int(history.status),
        "message": str(history.message),
        "diagnostics": dict(history.diagnostics),
        "units": units,
        "series": columns,
        "attitude_output": extra,
    }
    if magnetic:  # only then: an answer without magnetics is what it always was
        body["magnetics"] = magnetics_out(req.magnetics, inputs.design_options["magnetics"], magnetic)
    if getattr(req, "settling", None) is not None:
        body["settling"] = settling_out(req, inputs, history)
    return body


def table(req, inputs: SimulationInputs, history):
    """The series as a pyarrow Table: the JSON columns (zero-copy), units in the field metadata and
    everything else of the JSON response under the schema metadata key ``gg_attitude`` (JSON text)."""
    body = payload(req, inputs, history)
    series = body.pop("series")
    return table_from_columns(series, body["units"], {"gg_attitude": dumps(body).decode()})


def response(req, inputs: SimulationInputs, history, media: str) -> Response:
    """The HTTP response in the negotiated media type; X-Integrator-Success tells whether it finished."""
    headers = {"X-Integrator-Success": "true" if history.success else "false"}
    if media == CSV:
        return csv_response(series_columns(req, history), "simulation.csv", headers)
    if media in TABLE_TYPES:
        headers["Content-Disposition"] = f'attachment; filename="simulation.{SUFFIX[media]}"'
        return Response(table_bytes(table(req, inputs, history), media), media_type=media, headers=headers)
    return json_response(payload(req, inputs, history), headers)
