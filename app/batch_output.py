"""/v1/batch/stability: the parsed designs (app.batch_table) computed and written in bulk.

Out: equal-length columns (JSON ``columns``, CSV with a header row, or an Arrow or Parquet table);
an error row has null (an empty CSV field) in every column but ``error``.
"""

from dataclasses import dataclass

import numpy as np
import orjson
import pyarrow as pa

from core.orbit import Orbit
from core.stability.batch import CONDITION_NAMES, INVALID, MODE_NAMES, WHEEL_REGION, batch_stability
from core.stability.classification import REGION_NAMES, VERDICTS
from core.stability.k_plane import BOUNDARY_KEYS, BOUNDARY_NAMES

from .arrow_io import table_from_columns
from .batch_table import BatchInput
from .schemas.base import MAX_INERTIA_KG_M2
from .schemas.orbit import OrbitOut
from .schemas.results import CONVENTIONS

WHEEL_REGION_NAME = "pitch wheel: the rigid body's regions do not apply (verdicts are the gyrostat's)"


def _magnitude_errors(a: np.ndarray) -> dict:
    """Rows with a moment beyond MAX_INERTIA_KG_M2 (the single-design limit), as row errors."""
    out: dict = {}
    if a.size and a.max() <= MAX_INERTIA_KG_M2 and a.min() >= -MAX_INERTIA_KG_M2:
        return out  # none (two reductions instead of an (N, 3) array of magnitudes)
    for i, j in np.argwhere(np.abs(a) > MAX_INERTIA_KG_M2):
        if int(i) not in out:
            out[int(i)] = (f"inertia_kg_m2[{i}][{j}] must be at most {MAX_INERTIA_KG_M2:g} kg m^2 in magnitude, "
                           f"found {a[i, j]:g}")
    return out


UNITS = {
    "kx": "dimensionless", "ky": "dimensionless", "kz": "dimensionless",
    "ix_kg_m2": "kg m^2", "iy_kg_m2": "kg m^2", "iz_kg_m2": "kg m^2", "mean_motion_rad_s": "rad/s",
    **{f"{m}_frequency_rad_s": "rad/s" for m in MODE_NAMES},
    **{f"{m}_growth_rate_1_s": "1/s" for m in MODE_NAMES},
    "stability_margin": "dimensionless",
    **{f"condition_{c}": "dimensionless" for c in CONDITION_NAMES},
    "region_id": "code", "verdict": "label", "pitch_verdict": "label", "roll_yaw_verdict": "label",
    "nearest_boundary": "label", "error": "text",
}


@dataclass(frozen=True)
class BatchResult:
    """Columns ready to write: numeric (contiguous float64, NaN on error rows) and coded labels."""

    rows: int
    valid: np.ndarray
    numeric: dict
    region_id: np.ndarray
    verdict: np.ndarray
    pitch: np.ndarray
    roll_yaw: np.ndarray
    nearest: np.ndarray
    errors: dict
    include: frozenset
    orbit: Orbit | None
    tol: float
    wheel: bool = False
    """Some row has a pitch wheel (region_id WHEEL_REGION is then named in region_names)."""


def compute(inp: BatchInput) -> BatchResult:
    """core.stability.batch over the rows, merged with the per-row orbit and magnitude errors."""
    res = batch_stability(inp.inertias, inp.mean_motion_rad_s, max_rows=None, wheel_hz_n_m_s=inp.wheel_hz_n_m_s)
    errors = {e.row: e.message for e in res.errors}
    extra = dict(_magnitude_errors(inp.inertias))
    for i, m in inp.orbit_messages.items():
        extra[i] = f"{extra[i]}; {m}" if i in extra else m
    valid = res.valid.copy()
    for i, m in extra.items():
        errors[i] = f"{errors[i]}; {m}" if i in errors else m
        valid[i] = False
    bad = ~valid
    nan_rows = np.any(bad)

    def col(a):
        """The column as a contiguous float64 array, NaN on every bad row. The core's own columns are used as
        they are (they are this call's, contiguous, and NaN on the core's error rows already)."""
        if not (a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable):
            a = np.array(a, dtype=float)  # a contiguous copy
        if nan_rows:
            a[bad] = np.nan
        return a

    def freq_col(j):  # /v1/stability: 0 if none
        f = res.frequencies_rad_s[:, j]
        return np.where(np.isnan(f), 0.0, f)
    numeric = {"kx": col(res.k[:, 0]), "ky": col(res.k[:, 1]), "kz": col(res.k[:, 2])}
    if "inertia" in inp.include:
        for j, name in enumerate(("ix_kg_m2", "iy_kg_m2", "iz_kg_m2")):
            numeric[name] = np.ascontiguousarray(inp.inertias[:, j])
    if "mean_motion" in inp.include:
        numeric["mean_motion_rad_s"] = col(np.broadcast_to(inp.mean_motion_rad_s, (res.valid.size,)))
    for j, m in enumerate(MODE_NAMES):
        numeric[f"{m}_frequency_rad_s"] = col(freq_col(j))
    if "growth_rates" in inp.include:
        for j, m in enumerate(MODE_NAMES):
            numeric[f"{m}_growth_rate_1_s"] = col(res.growth_rates_1_s[:, j])
    numeric["stability_margin"] = col(res.stability_margin)
    if "conditions" in inp.include:
        for j, c in enumerate(CONDITION_NAMES):
            numeric[f"condition_{c}"] = col(res.conditions[:, j])

    def code(a):
        a = a.astype(np.int8, copy=True)
        a[bad] = INVALID
        return a

    return BatchResult(
        rows=int(res.valid.size), valid=valid, numeric=numeric, region_id=code(res.region_id),
        verdict=code(res.verdict), pitch=code(res.pitch), roll_yaw=code(res.roll_yaw),
        nearest=code(res.nearest_boundary), errors=dict(sorted(errors.items())), include=inp.include,
        orbit=inp.orbit, tol=res.tol, wheel=bool(np.any(res.region_id == WHEEL_REGION)),
    )


def _labels(codes: np.ndarray, names) -> list:
    table = np.array(list(names) + [None], dtype=object)  # INVALID (-1) picks the trailing None
    return table[codes].tolist()


def _error_column(result: BatchResult) -> list:
    out = [None] * result.rows
    for i, m in result.errors.items():
        out[i] = m
    return out


def column_names(include) -> list:
    """Column order of both JSON and CSV: numbers first, then codes and labels."""
    names = ["kx", "ky", "kz"]
    if "inertia" in include:
        names += ["ix_kg_m2", "iy_kg_m2", "iz_kg_m2"]
    if "mean_motion" in include:
        names.append("mean_motion_rad_s")
    names += [f"{m}_frequency_rad_s" for m in MODE_NAMES]
    if "growth_rates" in include:
        names += [f"{m}_growth_rate_1_s" for m in MODE_NAMES]
    names.append("stability_margin")
    if "conditions" in include:
        names += [f"condition_{c}" for c in CONDITION_NAMES]
    names += ["region_id", "verdict"]
    if "mode_verdicts" in include:
        names += ["pitch_verdict", "roll_yaw_verdict"]
    return names + ["nearest_boundary", "error"]


def json_payload(result: BatchResult) -> dict:
    columns = dict(result.numeric)
    if result.errors:
        columns["region_id"] = [None if v < 0 else v for v in result.region_id.tolist()]
    else:
        columns["region_id"] = result.region_id
    columns["verdict"] = _labels(result.verdict, VERDICTS)
    if "mode_verdicts" in result.include:
        columns["pitch_verdict"] = _labels(result.pitch, VERDICTS)
        columns["roll_yaw_verdict"] = _labels(result.roll_yaw, VERDICTS)
    columns["nearest_boundary"] = _labels(result.nearest, BOUNDARY_KEYS)
    columns["error"] = _error_column(result)
    body = envelope(result)
    errors = body.pop("errors")
    body["columns"] = {name: columns[name] for name in column_names(result.include)}
    body["errors"] = errors
    return body


def _coded(codes: np.ndarray, names) -> pa.DictionaryArray:
    """Labels as an Arrow dictionary column (int8 codes into the names; INVALID -> null), no per-row Python."""
    return pa.DictionaryArray.from_arrays(pa.array(codes, mask=codes < 0), pa.array(list(names), pa.string()))


def arrow_table(result: BatchResult) -> pa.Table:
    """The JSON columns as a pyarrow Table: numbers float64 (zero-copy; null on error rows), region_id int8,
    labels dictionary-encoded strings, error text; units in the field metadata and the rest of the JSON
    response (without columns) as JSON text under the schema metadata key ``gg_attitude``."""
    columns: dict = dict(result.numeric)
    columns["region_id"] = pa.array(result.region_id, mask=result.region_id < 0)
    columns["verdict"] = _coded(result.verdict, VERDICTS)
    if "mode_verdicts" in result.include:
        columns["pitch_verdict"] = _coded(result.pitch, VERDICTS)
        columns["roll_yaw_verdict"] = _coded(result.roll_yaw, VERDICTS)
    columns["nearest_boundary"] = _coded(result.nearest, BOUNDARY_KEYS)
    columns["error"] = pa.array(_error_column(result), pa.string())
    body = envelope(result)
    meta = {"gg_attitude": orjson.dumps(body).decode()}
    return table_from_columns({name: columns[name] for name in column_names(result.include)}, body["units"], meta)


def envelope(result: BatchResult) -> dict:
    """Everything of the JSON response but its columns."""
    names = column_names(result.include)
    return {
        "conventions": CONVENTIONS,
        "model": "gravity_gradient",
        "rows": result.rows,
        "valid_rows": int(result.valid.sum()),
        "error_rows": len(result.errors),
        "orbit": OrbitOut.from_core(result.orbit).model_dump(mode="json") if result.orbit is not None else None,
        "boundary_tol": result.tol,
        "region_names": {str(k): v for k, v in REGION_NAMES.items()}
        | ({str(WHEEL_REGION): WHEEL_REGION_NAME} if result.wheel else {}),
        "boundary_names": dict(zip(BOUNDARY_KEYS, BOUNDARY_NAMES, strict=True)),
        "units": {name: UNITS[name] for name in names},
        "errors": [{"row": i, "message": m} for i, m in result.errors.items()],
    }


def _csv_quote(text: str) -> bytes:
    return ('"' + text.replace('"', '""') + '"').encode()


def csv_body(result: BatchResult) -> bytes:
    """CSV with a header row: the numeric block in one orjson pass, the code/label block by table lookup."""
    names = column_names(result.include)
    numeric = [n for n in names if n in result.numeric]
    table = np.ascontiguousarray(np.column_stack([result.numeric[n] for n in numeric]))
    lines = orjson.dumps(table, option=orjson.OPT_SERIALIZE_NUMPY)[2:-2].replace(b"null", b"").split(b"],[")
    # every combination of region (0-9), verdicts and nearest boundary (+1: 0 is none, a wheel row), as
    # ",<region>,<verdict>,...,<nearest>,"
    mode = "mode_verdicts" in result.include
    v = [x.encode() for x in VERDICTS]
    b = [x.encode() for x in BOUNDARY_KEYS]
    nv, nb = len(VERDICTS), len(BOUNDARY_KEYS) + 1
    codes = ((result.region_id.astype(np.int64) * nv + result.verdict) * nv + result.pitch) * nv + result.roll_yaw
    codes = codes * nb + (result.nearest.astype(np.int64) + 1)
    uniq, inverse = np.unique(codes, return_inverse=True)
    labels = np.empty(uniq.size, dtype=object)
    for k, c in enumerate(uniq.tolist()):
        if c < 0:  # error rows (every code -1): written below
            labels[k] = b""
            continue
        rest, near = divmod(c, nb)
        rest, ry = divmod(rest, nv)
        rest, p = divmod(rest, nv)
        region, verdict = divmod(rest, nv)
        parts = [str(region).encode(), v[verdict]] + ([v[p], v[ry]] if mode else []) + [b[near - 1] if near else b""]
        labels[k] = b"," + b",".join(parts) + b",\n"
    lookup = labels[inverse.ravel()].tolist()
    empty = b"," * (4 + (2 if mode else 0))
    for i, m in result.errors.items():
        lookup[i] = empty + _csv_quote(m) + b"\n"
    header = ",".join(names).encode()
    out = [b""] * (2 * len(lines) + 1)  # header, then numbers and labels of each row in turn
    out[0] = header + b"\n"
    out[1::2] = lines
    out[2::2] = lookup
    return b"".join(out)
