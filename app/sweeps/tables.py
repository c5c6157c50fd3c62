"""The run table of a sweep: one row per run, its inputs and the metrics kept, as CSV or NDJSON.

Columns: run, grid_point (grid sweeps), the inputs (SI, unit in the name), the principal
moments used (tensor sweeps), integrator_success, the metrics chosen in the spec, error.
Rows come chunk by chunk from the store, in run order; only finished chunks are listed.
Floats are written in their shortest round-trip form, so equal numbers give equal bytes.
"""

import csv
import io

import numpy as np
import orjson

from core.stability import VERDICTS
from core.sweep import COL

METRIC_GROUPS = {
    "max_angle": ("max_abs_alpha_x_rad", "max_abs_alpha_y_rad", "max_abs_alpha_z_rad", "max_rotation_rad"),
    "bounded": ("bounded",),
    "linear_verdict": ("linear_verdict", "region_id"),
    "jacobi_drift": ("jacobi_relative_drift",),
    "damping": ("max_rotation_last_orbit_rad", "settled", "settling_time_s", "jacobi_relative_decrease",
                "jacobi_monotone"),
}
PRINCIPAL = ("inertia_x_kg_m2", "inertia_y_kg_m2", "inertia_z_kg_m2")
BOOLEAN = ("integrator_success", "bounded", "settled", "jacobi_monotone")


def input_name(quantity: str) -> str:
    """The run-table name of a core sweep quantity (unit in the name)."""
    if quantity.startswith("inertia_"):
        return quantity + "_kg_m2"
    if quantity.startswith(("wheel_", "damper_")):
        return quantity + "_n_m_s"
    if quantity.startswith("alpha_dot_"):
        return quantity + "_rad_s"
    return quantity + "_rad"


def columns(meta: dict) -> list[str]:
    names = ["run"] + (["grid_point"] if meta["grid_points"] > 1 else [])
    names += [input_name(q) for q in meta["quantities"]]
    if meta["layout"] == "tensor":
        names += list(PRINCIPAL)
    names.append("integrator_success")
    for m in meta["metrics"]:
        names += METRIC_GROUPS[m]
    return names + ["error"]


def _metric_cells(meta):
    return (list(PRINCIPAL) if meta["layout"] == "tensor" else []) + ["integrator_success"] + [
        c for m in meta["metrics"] for c in METRIC_GROUPS[m]]


def chunk_rows(meta: dict, chunk):
    """Plain Python rows of one finished chunk (None where there is no value)."""
    cells = _metric_cells(meta)
    idx = [COL[c] for c in cells]
    grid = meta["grid_points"] > 1
    per_point = meta["runs_per_point"]
    errors = {int(i): m for i, m in (chunk.errors or [])}
    inputs = chunk.inputs.tolist()
    metrics = chunk.metrics[:, idx]
    has = ~np.isnan(metrics)
    values = np.where(has, metrics, 0.0).tolist()
    has = has.tolist()
    kinds = [("bool" if c in BOOLEAN else "verdict" if c == "linear_verdict" else
              "int" if c == "region_id" else "float") for c in cells]
    for r in range(chunk.stop - chunk.start):
        run = chunk.start + r
        row = [run] + ([run // per_point] if grid else []) + inputs[r]
        for v, ok, kind in zip(values[r], has[r], kinds):
            if not ok:
                row.append(None)
            elif kind == "bool":
                row.append(v == 1.0)
            elif kind == "verdict":
                row.append(VERDICTS[int(v)])
            elif kind == "int":
                row.append(int(v))
            else:
                row.append(v)
        row.append(errors.get(r))
        yield row


def _csv_cell(v):
    if v is None:
        return ""
    if v is True:
        return "true"
    if v is False:
        return "false"
    return v


def csv_stream(meta: dict, chunks):
    """CSV bytes, a header then one block per chunk."""
    names = columns(meta)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(names)
    yield buf.getvalue().encode()
    for chunk in chunks:
        buf.seek(0)
        buf.truncate()
        writer.writerows([_csv_cell(v) for v in row] for row in chunk_rows(meta, chunk))
        yield buf.getvalue().encode()


def ndjson_stream(meta: dict, chunks):
    """One JSON object per line and run."""
    names = columns(meta)
    for chunk in chunks:
        yield b"".join(orjson.dumps(dict(zip(names, row))) + b"\n" for row in chunk_rows(meta, chunk))
