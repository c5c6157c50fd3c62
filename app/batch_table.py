"""/v1/batch/stability: many designs per request, read in bulk (computed and written by app.batch_output).

The body is not parsed into pydantic models per row: JSON is read with orjson and the rows become
one numpy array; CSV is read the same way (its data lines are turned into one JSON array of rows,
with a row-by-row fallback that names a bad cell); shapes, types and finiteness are checked in
bulk. Malformed input is a 422 naming the row and column; rows that parse but are not a physical
body (or orbit) become per-row errors and the other rows are answered (core.stability.batch).
The models below document the format in OpenAPI and validate only the small parts (the orbit).

CSV in: a header row, then one design per line::

    Ix,Iy,Iz[,altitude_km|radius_km|period_s|mean_motion_rad_s]
    100,200,250[,500]

The first three columns are the principal moments (kg m^2; names Ix, Iy, Iz, case-insensitive,
optionally with the suffix _kg_m2). A fourth column gives each row its own circular orbit;
without it, the orbit comes from the query string (exactly one of altitude_km, radius_km,
period_s, mean_motion_rad_s), and mu_km3_s2 / body_radius_km may be given there in both cases.

Arrow IPC and Parquet bodies hold the CSV body's columns; app.table_body reads them within the row
limit, their schema checked before any row is decoded.
"""

import uuid
from dataclasses import dataclass

import numpy as np
import orjson
import pyarrow as pa
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError

from core.orbit import Orbit, mean_motion_from_sizes

from .errors import LimitExceededError, clip, shown, validation_errors
from .schemas.base import KM, KM3
from .schemas.batch import INCLUDE, ORBIT_QUERY, BatchOrbitsIn, BatchStabilityRequest
from .schemas.gyrostat import MAX_WHEEL_N_M_S
from .schemas.orbit import CIRCULAR_SIZES, SIZE_LIMITS, OrbitIn
from .table_body import read_table

# --- reading ------------------------------------------------------------------------------------


def invalid(items) -> None:
    """Raise a 422 with plain messages: items are (field or None, message)."""
    raise RequestValidationError([
        {"type": "value_error", "loc": ("body", field) if field else ("body",), "msg": message, "input": None,
         "ctx": {"error": message}}
        for field, message in items
    ])


def _pydantic_items(errors, prefix=()) -> list:
    """(field, message) pairs for pydantic errors at prefix, in the service's plain words."""
    shifted = [{**e, "loc": ("body", *prefix, *e.get("loc", ()))} for e in errors]
    return [(e["field"], e["message"])
            for e in validation_errors(RequestValidationError(shifted), BatchStabilityRequest)]


def _is_number(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float))


@dataclass(frozen=True)
class BatchInput:
    """A parsed request: moments (N, 3), the mean motion (one or per row) and per-row orbit errors."""

    inertias: np.ndarray
    mean_motion_rad_s: float | np.ndarray
    orbit: Orbit | None
    orbit_bad: np.ndarray | None
    orbit_messages: dict
    include: frozenset
    media: str
    wheel_hz_n_m_s: float | np.ndarray | None = None
    """A pitch wheel hz (N m s): one for every row, one per row, or none."""


def _check_row_limit(n_rows: int, name: str, max_rows: int) -> None:
    if n_rows > max_rows:
        raise LimitExceededError(f"{name} has {n_rows} rows; the limit is {max_rows} (GG_MAX_BATCH_ROWS)", field=name)


def _rows_array(rows, name, max_rows, may_hold_bools) -> np.ndarray:
    """(N, 3) float array from a JSON list of rows, or a 422 naming the first bad rows."""
    if not isinstance(rows, list):
        invalid([(name, f"must be a list of [Ix, Iy, Iz] rows (kg m^2), found {shown(rows)}")])
    if not rows:
        invalid([(name, "must have at least 1 row, found 0")])
    _check_row_limit(len(rows), name, max_rows)
    try:
        a = np.array(rows)
        ok = a.ndim == 2 and a.shape[1] == 3 and a.dtype.kind in "fiu"
    except (ValueError, TypeError, OverflowError):
        ok = False
    if not ok or may_hold_bools:
        bad = []
        for i, row in enumerate(rows):
            if not isinstance(row, list) or len(row) != 3:
                bad.append((f"{name}[{i}]", f"must be [Ix, Iy, Iz], three numbers (kg m^2); found {shown(row)}"))
            else:
                bad += [(f"{name}[{i}][{j}]", f"must be a number, found {shown(v)}")
                        for j, v in enumerate(row) if not _is_number(v)]
            if len(bad) >= 5:
                break
        if bad:
            invalid(bad)
        a = np.array(rows, dtype=float)
    return a.astype(float, copy=False)


def _column_array(values, name, n_rows, may_hold_bools) -> np.ndarray:
    if not isinstance(values, list):
        invalid([(name, f"must be a list of numbers, one per row, found {shown(values)}")])
    if len(values) != n_rows:
        invalid([(name, f"must have one value per row of inertia_kg_m2: expected {n_rows}, found {len(values)}")])
    try:
        a = np.array(values)
        ok = a.ndim == 1 and a.dtype.kind in "fiu"
    except (ValueError, TypeError, OverflowError):
        ok = False
    if not ok or may_hold_bools:
        bad = [(f"{name}[{i}]", f"must be a number, found {shown(v)}") for i, v in enumerate(values)
               if not _is_number(v)][:5]
        if bad:
            invalid(bad)
        a = np.array(values, dtype=float)
    return a.astype(float, copy=False)


def _include(value, where) -> frozenset:
    if value is None:
        return frozenset()
    items = value.split(",") if isinstance(value, str) else value
    if not isinstance(items, list) or not all(isinstance(v, str) for v in items):
        invalid([(where, f"must be a list of names from {', '.join(INCLUDE)}; found {shown(value)}")])
    names = [v.strip() for v in items if v.strip()]
    unknown = [v for v in names if v not in INCLUDE]
    if unknown:
        invalid([(where, f"must name column groups from {', '.join(INCLUDE)}; found {', '.join(unknown)}")])
    return frozenset(names)


def _single_orbit(data, where) -> Orbit:
    try:
        orbit = OrbitIn.model_validate(data)
    except ValidationError as e:
        invalid(_pydantic_items(e.errors(include_url=False), (where,) if where else ()))
    return orbit.to_core()


SI_SIZE = {"altitude_km": ("altitude_m", KM), "radius_km": ("radius_m", KM), "period_s": ("period_s", 1.0),
           "mean_motion_rad_s": ("mean_motion_rad_s", 1.0)}
"""Each request size's core.orbit name and its factor to SI."""


def per_row_orbits(size: str, values: np.ndarray, mu_km3_s2: float, body_radius_km: float, where: str):
    """Mean motion per row (rad/s) from core.orbit.mean_motion_from_sizes, with the rows that are out of
    OrbitIn's range or not a circular orbit outside the body: (n, bad mask, {row: message})."""
    v = values
    with np.errstate(invalid="ignore"):
        in_range = np.isfinite(v) & (v > 0) & (v <= SIZE_LIMITS[size])
    name, factor = SI_SIZE[size]
    with np.errstate(over="ignore", invalid="ignore"):  # out-of-range rows overflow; in_range marks them bad
        orbits = mean_motion_from_sizes(name, v * factor, mu_km3_s2 * KM3, body_radius_km * KM)
    bad = ~in_range | ~orbits.valid
    messages = {}
    for i in np.flatnonzero(bad):
        x = float(v[i])
        if not in_range[i]:
            messages[int(i)] = f"{where}[{i}] must be > 0 and <= {SIZE_LIMITS[size]:g}, found {x:g}"
        else:
            messages[int(i)] = (f"{where}[{i}] = {x:g} puts the orbit radius {orbits.radius_m[i] / KM:.10g} km inside "
                                f"the central body (body_radius_km = {body_radius_km:.10g})")
    return np.where(bad, 1.0, orbits.mean_motion_rad_s), bad, messages


def _check_finite(a: np.ndarray, names, csv: bool, table: bool = False) -> None:
    bad = ~np.isfinite(a)
    if np.any(bad):
        items = []
        for i, j in np.argwhere(bad)[:5].tolist():
            if table:  # an Arrow or Parquet body has rows but no lines
                items.append((f"row {i}", f"row {i}, column {names[j]}: must be a finite number, found {a[i, j]}"))
            elif csv:
                items.append((f"row {i}", f"row {i} (line {i + 2}), column {names[j]}: must be a finite number, "
                                          f"found {a[i, j]}"))
            else:
                items.append((f"inertia_kg_m2[{i}][{j}]", f"must be a finite number, found {a[i, j]}"))
        invalid(items)


_ROWS_KEY = b'"inertia_kg_m2"'
_NUMBER_CHARS = b"0123456789+-.eE"
_WHITESPACE = b" \t\r\n"
_BRACKETS_TO_SPACES = bytes.maketrans(b"[]", b"  ")
_PLACEHOLDER = "inertia_kg_m2 read in bulk " + uuid.uuid4().hex
"""Stands for the rows in the rest of the body while that is parsed (unguessable: a body cannot hold it)."""


def _rows_skeleton(n_rows: int) -> bytes:
    """What is left of [[Ix, Iy, Iz], ...] (n_rows rows, no whitespace) without the numbers' characters."""
    return b"[[,," + b"],[,," * (n_rows - 1) + b"]]"


def _rows_in(compact: bytes) -> int | None:
    """N if compact is [[a,b,c],...,[x,y,z]] (N rows) where a ... z are made of a number's characters, else None:
    the brackets and commas in that order, the brackets of [[, ],[ and ]] side by side."""
    skeleton = compact.translate(None, _NUMBER_CHARS)
    n_rows = (len(skeleton) - 1) // 5
    if (n_rows < 1 or skeleton != _rows_skeleton(n_rows) or not compact.startswith(b"[[")
            or compact.count(b"],[") != n_rows - 1):
        return None
    return n_rows


def _bulk_rows(body: bytes):
    """(the body's JSON object, its inertia_kg_m2 as an (N, 3) float array, the body's text but the rows) when
    that array is plain [[Ix, Iy, Iz], ...] numbers, else None (the general reader then reads the body and names
    any problem).

    The 400,000 Python objects of 100,000 nested rows are most of a bulk request's parse time: the rows are
    cut out of the text (up to the first ``]]``), checked to be rows of three numbers (:func:`_rows_in`, after
    removing whitespace if there is any), and parsed as one flat list (the brackets turned into spaces; orjson, the
    same numbers as the general reader); the rest of the body is parsed with a placeholder in their place,
    which must come back as the top-level inertia_kg_m2 (so a key inside a string, a nested key or a
    repeated key all take the general reader). Each step is one pass of C over the bytes."""
    key = body.find(_ROWS_KEY)
    start = body.find(b"[", key) if key >= 0 else -1
    if start < 0 or body[key + len(_ROWS_KEY):start].strip() != b":":
        return None
    close = np.frombuffer(body, dtype=np.uint8)[start:] == ord("]")
    pair = close[:-1] & close[1:]  # the first "]]" from start (bytes.find is slow on a frequent "]")
    at = int(np.argmax(pair)) if pair.size else 0
    if not pair.size or not pair[at]:
        return None
    end = start + at + 2
    compact = body[start:end]
    n_rows = _rows_in(compact)
    if n_rows is None:
        compact = compact.translate(None, _WHITESPACE)  # whitespace between (or inside) the numbers
        n_rows = _rows_in(compact)
        if n_rows is None:
            return None
    flat = bytearray(compact.translate(_BRACKETS_TO_SPACES))  # "  1,2,3 , 4,5,6  "
    flat[0], flat[-1] = ord("["), ord("]")
    rest = body[:start] + b'"' + _PLACEHOLDER.encode() + b'"' + body[end:]
    try:
        values = orjson.loads(flat)
        data = orjson.loads(rest)
    except orjson.JSONDecodeError:
        return None
    if not isinstance(data, dict) or data.get("inertia_kg_m2") != _PLACEHOLDER or len(values) != 3 * n_rows:
        return None
    try:
        rows = np.array(values, dtype=float).reshape(n_rows, 3)
    except (ValueError, TypeError, OverflowError):
        return None
    return data, rows, rest


WHEEL_COLUMN = "wheel_hz_n_m_s"


def _wheel(value, n_rows: int, may_hold_bools: bool):
    """wheel_hz_n_m_s of a JSON body: one number for every row, or an array with one per row (N m s)."""
    if value is None:
        return None
    if _is_number(value):
        hz = float(value)
        if not (np.isfinite(hz) and abs(hz) <= MAX_WHEEL_N_M_S):
            invalid([(WHEEL_COLUMN, f"must be a finite number of at most {MAX_WHEEL_N_M_S:g} N m s in magnitude, "
                                    f"found {shown(value)}")])
        return hz
    hz = _column_array(value, WHEEL_COLUMN, n_rows, may_hold_bools)
    _check_wheel_column(hz)
    return hz


def _check_wheel_column(hz: np.ndarray) -> None:
    bad = np.flatnonzero(~np.isfinite(hz) | (np.abs(hz) > MAX_WHEEL_N_M_S))
    if bad.size:
        invalid([(f"{WHEEL_COLUMN}[{int(i)}]", f"must be a finite number of at most {MAX_WHEEL_N_M_S:g} N m s in "
                                               f"magnitude, found {shown(float(hz[i]))}") for i in bad[:5]])


def parse_json(body: bytes, query: dict, settings) -> BatchInput:
    if query:
        invalid([(None, f"query parameters ({', '.join(query)}) apply to CSV bodies; with JSON give orbit or "
                        "orbits and include in the body")])
    bulk = _bulk_rows(body)
    try:
        data = bulk[0] if bulk is not None else orjson.loads(body)
    except orjson.JSONDecodeError as e:
        invalid([(None, f"the request body is not valid JSON: {e}")])
    if not isinstance(data, dict):
        invalid([(None, "the request body must be a JSON object sent with Content-Type: application/json, or CSV "
                        "sent with Content-Type: text/csv")])
    raw = [{"type": "extra_forbidden", "loc": (k,), "input": None}
           for k in data if k not in BatchStabilityRequest.model_fields]
    if "inertia_kg_m2" not in data:
        raw.append({"type": "missing", "loc": ("inertia_kg_m2",), "input": None})
    items = _pydantic_items(raw)
    if (data.get("orbit") is None) == (data.get("orbits") is None):
        found = "both" if data.get("orbit") is not None else "neither"
        items.append((None, f"give orbit (one for every row) or orbits (one per row); found {found}"))
    if items:
        invalid(items)
    include = _include(data.get("include"), "include")
    text = bulk[2] if bulk is not None else body  # the rows read in bulk are numbers only
    may_hold_bools = b"true" in text or b"false" in text
    if bulk is not None:
        inertias = bulk[1]
        _check_row_limit(inertias.shape[0], "inertia_kg_m2", settings.max_batch_rows)
    else:
        inertias = _rows_array(data["inertia_kg_m2"], "inertia_kg_m2", settings.max_batch_rows, may_hold_bools)
    _check_finite(inertias, ("Ix", "Iy", "Iz"), csv=False)
    wheel = _wheel(data.get(WHEEL_COLUMN), inertias.shape[0], may_hold_bools)
    if data.get("orbit") is not None:
        orbit = _single_orbit(data["orbit"], "orbit")
        return BatchInput(inertias, orbit.mean_motion_rad_s, orbit, None, {}, include, "json", wheel)
    orbits = data["orbits"]
    if not isinstance(orbits, dict):
        invalid([("orbits", f"must be an object with one size array (altitude_km, radius_km, period_s or "
                            f"mean_motion_rad_s), found {shown(orbits)}")])
    raw = [{"type": "extra_forbidden", "loc": (k,), "input": None}
           for k in orbits if k not in BatchOrbitsIn.model_fields]
    items = _pydantic_items(raw, ("orbits",))
    sizes = [k for k in CIRCULAR_SIZES if orbits.get(k) is not None]
    if len(sizes) != 1:
        items.append(("orbits", f"give exactly one of {', '.join(CIRCULAR_SIZES)} (an array, one value per row); "
                                f"found {', '.join(sizes) or 'none'}"))
    if items:
        invalid(items)
    try:
        scalars = BatchOrbitsIn.model_validate({k: orbits[k] for k in ("mu_km3_s2", "body_radius_km") if k in orbits})
    except ValidationError as e:
        invalid(_pydantic_items(e.errors(include_url=False), ("orbits",)))
    size = sizes[0]
    values = _column_array(orbits[size], f"orbits.{size}", inertias.shape[0], may_hold_bools)
    n, bad, messages = per_row_orbits(size, values, scalars.mu_km3_s2, scalars.body_radius_km, f"orbits.{size}")
    return BatchInput(inertias, n, None, bad, messages, include, "json", wheel)


def _csv_cell_problem(lines, names, first_line):
    """The first problems of CSV data lines that the fast path could not read, or the values."""
    width = len(names)
    out, problems = [], []
    for r, line in enumerate(lines):
        cells = line.split(",")
        if len(cells) != width:
            problems.append((f"row {r}", f"row {r} (line {first_line + r}) has {len(cells)} fields, expected {width} "
                                         f"({', '.join(names)})"))
        else:
            row = []
            for name, cell in zip(names, cells, strict=True):
                try:
                    row.append(float(cell))
                except ValueError:
                    problems.append((f"row {r}", f"row {r} (line {first_line + r}), column {name}: cannot read "
                                                 f"{clip(cell.strip(), 40)!r} as a number"))
                    break
            out.append(row)
        if len(problems) >= 5:
            break
    if problems:
        invalid(problems)
    return np.array(out, dtype=float)


def _check_query(query: dict) -> None:
    unknown = [k for k in query if k not in ORBIT_QUERY + ("include",)]
    if unknown:
        invalid([(k, f"is not a known query parameter; allowed are {', '.join(ORBIT_QUERY + ('include',))}")
                 for k in unknown])


def _check_header(names: list, shown_header: str, lead: str = "the first line must be the header") -> list:
    """The column names lower-cased without _kg_m2 (and without a last wheel_hz_n_m_s column), or a 422:
    Ix,Iy,Iz[,<orbit size>][,wheel_hz_n_m_s] (CSV header or table)."""
    lower = [h.lower().removesuffix("_kg_m2") for h in names]
    if len(lower) >= 4 and lower[-1] == WHEEL_COLUMN:  # an optional last column: each row's wheel
        lower = lower[:-1]
    if lower[:3] != ["ix", "iy", "iz"] or len(lower) > 4 or (len(lower) == 4 and lower[3] not in CIRCULAR_SIZES):
        invalid([("header", f"{lead} Ix,Iy,Iz or Ix,Iy,Iz,<orbit size> with the size one "
                            f"of {', '.join(CIRCULAR_SIZES)}, optionally followed by {WHEEL_COLUMN}; found "
                            f"{clip(shown_header, 80)!r}")])
    return lower


def parse_csv(body: bytes, query: dict, settings) -> BatchInput:
    _check_query(query)
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as e:
        invalid([(None, f"the CSV body is not UTF-8 text ({e.reason} at byte {e.start})")])
    text = text.lstrip("\ufeff").replace("\r\n", "\n").strip()
    header, _, data = text.partition("\n")
    names = [h.strip() for h in header.split(",")]
    lower = _check_header(names, header)
    if not data.strip():
        invalid([(None, "the CSV body has a header but no data rows")])
    rows = data.count("\n") + 1
    if rows > settings.max_batch_rows:
        raise LimitExceededError(f"the CSV body has {rows} rows; the limit is {settings.max_batch_rows} "
                                 "(GG_MAX_BATCH_ROWS)", field="inertia_kg_m2")
    width = len(names)
    a = None
    if "[" not in data and "]" not in data and "true" not in data and "false" not in data:
        try:  # fast path: the data lines are JSON arrays of numbers once bracketed
            a = np.array(orjson.loads("[[" + data.replace("\n", "],[") + "]]"))
            if a.ndim != 2 or a.shape != (rows, width) or a.dtype.kind not in "fiu":
                a = None  # the row-by-row reader names the problem
        except (orjson.JSONDecodeError, ValueError, TypeError, OverflowError):
            a = None
    if a is None:
        a = _csv_cell_problem(data.split("\n"), names, first_line=2)
    return _rows_input(names, lower, a.astype(float, copy=False), query, "csv")


def _check_table_schema(schema: pa.Schema) -> None:
    """The CSV body's columns (Ix, Iy, Iz[, orbit size][, wheel]), each of an integer or floating-point type:
    checked on the body's schema, before any row is decoded."""
    names = [str(n) for n in schema.names]
    _check_header(names, ",".join(names), "the table's columns must be")
    problems = [(field.name, f"column {field.name} must hold numbers (an integer or floating-point type), "
                             f"found {field.type}")
                for field in schema if not (pa.types.is_floating(field.type) or pa.types.is_integer(field.type))]
    if problems:
        invalid(problems)


def parse_table(body: bytes, query: dict, settings, media: str) -> BatchInput:
    """An Arrow IPC or Parquet body: the CSV body's columns (Ix, Iy, Iz[, orbit size]) as numeric
    columns without nulls, and the CSV body's query parameters. The schema is checked, and the rows
    counted, before the data are decoded (app.table_body)."""
    _check_query(query)
    table = read_table(body, media, settings.max_batch_rows, _check_table_schema)
    names = [str(n) for n in table.column_names]
    lower = _check_header(names, ",".join(names), "the table's columns must be")
    if table.num_rows == 0:
        invalid([(None, "the table has the columns but no rows")])
    problems = []
    for name, column in zip(names, table.columns, strict=True):
        if column.null_count:
            first = int(np.flatnonzero(column.is_null().to_numpy(zero_copy_only=False))[0])
            problems.append((name, f"column {name} has {column.null_count} null values (the first in row {first}); "
                                   "every row needs a number"))
    if problems:
        invalid(problems)
    a = np.column_stack([column.to_numpy().astype(float, copy=False) for column in table.columns])
    return _rows_input(names, lower, a, query, "table")


def _rows_input(names: list, lower: list, a: np.ndarray, query: dict, media: str) -> BatchInput:
    """The request from the rows of a CSV or table body (N, 3 or 4) and the query parameters."""
    width = len(names)
    _check_finite(a, names, csv=True, table=media == "table")
    include = _include(query.get("include"), "include")
    given = {}
    for k in ORBIT_QUERY:
        if k in query:
            try:
                given[k] = float(query[k])
            except ValueError:
                invalid([(k, f"must be a number, found {query[k]!r}")])
    inertias = np.ascontiguousarray(a[:, :3])
    wheel = None
    if len(names) > len(lower):  # the last column is each row's wheel (_check_header)
        wheel = np.ascontiguousarray(a[:, -1])
        _check_wheel_column(wheel)
        width -= 1
    if width == 3:
        sizes = [k for k in CIRCULAR_SIZES if k in given]
        if len(sizes) != 1:
            invalid([(None, "give the orbit: a fourth CSV column (altitude_km, radius_km, period_s or "
                            "mean_motion_rad_s) or exactly one of them as a query parameter, e.g. "
                            f"?altitude_km=500; found {', '.join(sizes) or 'none'}")])
        orbit = _single_orbit(given, None)
        return BatchInput(inertias, orbit.mean_motion_rad_s, orbit, None, {}, include, media, wheel)
    size = lower[3]
    extra = [k for k in CIRCULAR_SIZES if k in given]
    if extra:
        invalid([(extra[0], f"the CSV column {names[3]} gives each row's orbit; do not also give {extra[0]}")])
    try:
        scalars = BatchOrbitsIn.model_validate({k: given[k] for k in ("mu_km3_s2", "body_radius_km") if k in given})
    except ValidationError as e:
        invalid(_pydantic_items(e.errors(include_url=False)))
    n, bad, messages = per_row_orbits(size, np.ascontiguousarray(a[:, 3]), scalars.mu_km3_s2, scalars.body_radius_km,
                                      size)
    return BatchInput(inertias, n, None, bad, messages, include, media, wheel)
