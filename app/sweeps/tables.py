"""The run table of a sweep: one row per run, its inputs and the metrics kept, as CSV, NDJSON, an
Arrow IPC stream or Parquet.

Columns: run, grid_point (grid sweeps), the inputs (SI, unit in the name), the principal
moments used (tensor sweeps), integrator_success, the metrics chosen in the spec, error.
Rows come chunk by chunk from the store, in run order; only finished chunks are listed.
Floats are written in their shortest round-trip form, so equal numbers give equal bytes.
"""

import csv
import io

import numpy as np
import orjson
import pyarrow as pa
import pyarrow.parquet as pq

from core.stability.classification import VERDICTS
from core.sweep.runs import COL

from ..arrow_io import BatchStreamWriter, column_array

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


MAGNETIC_UNITS = {"moment": "_a_m2", "volume": "_m3", "coercivity": "_a_m", "remanence": "_t", "saturation": "_t"}
"""The unit suffix of a magnet or rod column (core.sweep.inputs.MAGNET_MOMENT, ROD_PARAMETERS)."""


def input_name(quantity: str) -> str:
    """The run-table name of a core sweep quantity (unit in the name)."""
    if quantity.startswith("inertia_"):
        return quantity + "_kg_m2"
    if quantity.startswith(("wheel_", "damper_")):
        return quantity + "_n_m_s"
    if quantity.startswith("alpha_dot_"):
        return quantity + "_rad_s"
    if quantity.startswith(("rod_", "magnet_")):
        return quantity + MAGNETIC_UNITS[quantity.rsplit("_", 1)[-1]]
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
    kinds = [_kind(c) for c in cells]
    for r in range(chunk.stop - chunk.start):
        run = chunk.start + r
        row = [run] + ([run // per_point] if grid else []) + inputs[r]
        for v, ok, kind in zip(values[r], has[r], kinds, strict=True):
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
        yield b"".join(orjson.dumps(dict(zip(names, row, strict=True))) + b"\n" for row in chunk_rows(meta, chunk))


# --- Arrow and Parquet ---------------------------------------------------------------------------


def _kind(cell: str) -> str:
    if cell in BOOLEAN:
        return "bool"
    return "verdict" if cell == "linear_verdict" else "int" if cell == "region_id" else "float"


_TYPES = {"bool": pa.bool_(), "verdict": pa.dictionary(pa.int8(), pa.string()), "int": pa.int64(),
          "float": pa.float64()}


def arrow_schema(meta: dict) -> pa.Schema:
    """The run table's Arrow schema: the CSV columns, typed (run and grid_point int64, inputs float64,
    integrator_success and bounded bool, linear_verdict dictionary-encoded, region_id int64, error string)."""
    names = columns(meta)
    cells = _metric_cells(meta)
    head = [n for n in names if n not in cells and n != "error"]
    fields = [pa.field(n, pa.int64() if n in ("run", "grid_point") else pa.float64()) for n in head]
    fields += [pa.field(c, _TYPES[_kind(c)]) for c in cells]
    return pa.schema(fields + [pa.field("error", pa.string())])


def chunk_batch(meta: dict, chunk, schema: pa.Schema) -> pa.RecordBatch:
    """One finished chunk as an Arrow record batch, column by column (no per-row Python but the errors)."""
    cells = _metric_cells(meta)
    run = np.arange(chunk.start, chunk.stop, dtype=np.int64)
    arrays = [pa.array(run)]
    if meta["grid_points"] > 1:
        arrays.append(pa.array(run // meta["runs_per_point"]))
    inputs = np.asarray(chunk.inputs, dtype=np.float64)
    arrays += [column_array(np.ascontiguousarray(inputs[:, j])) for j in range(inputs.shape[1])]
    verdicts = pa.array(list(VERDICTS), pa.string())
    for c in cells:
        v = np.ascontiguousarray(chunk.metrics[:, COL[c]], dtype=np.float64)
        missing = np.isnan(v)
        kind = _kind(c)
        if kind == "bool":
            arrays.append(pa.array(v == 1.0, mask=missing))
        elif kind == "verdict":
            codes = np.where(missing, 0, v).astype(np.int8)
            arrays.append(pa.DictionaryArray.from_arrays(pa.array(codes, mask=missing), verdicts))
        elif kind == "int":
            arrays.append(pa.array(np.where(missing, 0, v).astype(np.int64), mask=missing))
        else:
            arrays.append(column_array(v))
    errors: list = [None] * (chunk.stop - chunk.start)
    for i, m in chunk.errors or []:
        errors[int(i)] = m
    arrays.append(pa.array(errors, pa.string()))
    return pa.RecordBatch.from_arrays(arrays, schema=schema)


def arrow_stream(meta: dict, chunks):
    """Arrow IPC stream bytes: the schema, then one record batch per chunk, then the end marker."""
    schema = arrow_schema(meta)
    writer = BatchStreamWriter(schema)
    for chunk in chunks:
        yield writer.write(chunk_batch(meta, chunk, schema))
    yield writer.close()


def parquet_stream(meta: dict, chunks):
    """One Parquet file (a row group per chunk), yielded whole once written: Parquet's footer comes last."""
    schema = arrow_schema(meta)
    buf = io.BytesIO()
    with pq.ParquetWriter(buf, schema, compression="zstd") as writer:
        for chunk in chunks:
            writer.write_batch(chunk_batch(meta, chunk, schema))
    yield buf.getvalue()
