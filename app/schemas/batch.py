"""/v1/batch/stability: many designs per request, read and written in bulk.

The body is not parsed into pydantic models per row: JSON is read with orjson and the rows become
one numpy array; CSV is read the same way (its data lines are turned into one JSON array of rows,
with a row-by-row fallback that names a bad cell); shapes, types and finiteness are checked in
bulk. Malformed input is a 422 naming the row and column; rows that parse but are not a physical
body (or orbit) become per-row errors and the other rows are answered (core.batch_stability).
The models below document the format in OpenAPI and validate only the small parts (the orbit).

CSV in: a header row, then one design per line::

    Ix,Iy,Iz[,altitude_km|radius_km|period_s|mean_motion_rad_s]
    100,200,250[,500]

The first three columns are the principal moments (kg m^2; names Ix, Iy, Iz, case-insensitive,
optionally with the suffix _kg_m2). A fourth column gives each row its own circular orbit;
without it, the orbit comes from the query string (exactly one of altitude_km, radius_km,
period_s, mean_motion_rad_s), and mu_km3_s2 / body_radius_km may be given there in both cases.

Out: equal-length columns (JSON ``columns``, or CSV with a header row); an error row has null
(an empty CSV field) in every column but ``error``.
"""

import math
from dataclasses import dataclass

import numpy as np
import orjson
from fastapi.exceptions import RequestValidationError
from pydantic import Field, ValidationError

from core.batch_stability import CONDITION_NAMES, INVALID, MODE_NAMES, batch_stability
from core.orbit import Orbit
from core.robustness import BOUNDARY_KEYS, BOUNDARY_NAMES
from core.stability import REGION_NAMES, VERDICTS

from ..errors import LimitExceededError, validation_errors
from .common import (
    CIRCULAR_SIZES,
    CONVENTIONS,
    KM,
    KM3,
    MAX_INERTIA_KG_M2,
    Conventions,
    OrbitIn,
    OrbitOut,
    RequestModel,
    ResponseModel,
)

INCLUDE = ("mode_verdicts", "growth_rates", "conditions", "mean_motion", "inertia")
"""Optional column groups (the default columns are always present)."""

ORBIT_QUERY = CIRCULAR_SIZES + ("mu_km3_s2", "body_radius_km")

SIZE_LIMITS = {"altitude_km": 1e9, "radius_km": 1e9, "period_s": 1e12, "mean_motion_rad_s": 10.0}
"""Upper bounds of a per-row orbit size, as OrbitIn's."""


# --- the format, for OpenAPI --------------------------------------------------------------------


class BatchOrbitsIn(RequestModel):
    """One circular orbit per row: exactly one size array, as long as inertia_kg_m2."""

    altitude_km: list[float] | None = Field(None, description="Altitude of each row's circular orbit (km).")
    radius_km: list[float] | None = Field(None, description="Orbit radius of each row (km).")
    period_s: list[float] | None = Field(None, description="Orbital period of each row (s).")
    mean_motion_rad_s: list[float] | None = Field(None, description="Mean motion of each row (rad/s).")
    mu_km3_s2: float = Field(
        OrbitIn.model_fields["mu_km3_s2"].default, gt=0, le=1e12, strict=True,
        description="Gravitational parameter of the central body, all rows (km^3/s^2); Earth by default.",
    )
    body_radius_km: float = Field(
        OrbitIn.model_fields["body_radius_km"].default, ge=0, le=1e7, strict=True,
        description="Radius of the central body, all rows (km); Earth by default.",
    )


class BatchStabilityRequest(RequestModel):
    """Many designs: principal moments per row, one orbit for all rows (orbit) or one per row (orbits)."""

    inertia_kg_m2: list[list[float]] = Field(
        description="Principal moments [Ix, Iy, Iz] of each design (kg m^2); at most GG_MAX_BATCH_ROWS rows (count)."
    )
    orbit: OrbitIn | None = Field(None, description="One circular orbit for every row.")
    orbits: BatchOrbitsIn | None = Field(None, description="Instead of orbit: one circular orbit per row.")
    include: list[str] = Field(
        default_factory=list,
        description=(
            "Optional column groups: mode_verdicts (pitch_verdict, roll_yaw_verdict), growth_rates (three "
            "*_growth_rate_1_s), conditions (the four condition values), mean_motion (mean_motion_rad_s), "
            "inertia (ix_kg_m2, iy_kg_m2, iz_kg_m2)."
        ),
    )


BATCH_EXAMPLES = {
    "three": {
        "summary": "Three designs on one 500 km orbit; the third violates the triangle inequality",
        "value": {
            "inertia_kg_m2": [[100.0, 200.0, 250.0], [100.0, 190.0, 95.0], [50.0, 100.0, 200.0]],
            "orbit": {"altitude_km": 500.0},
        },
    },
    "per_row_orbits": {
        "summary": "One orbit per row, with mode verdicts and conditions",
        "value": {
            "inertia_kg_m2": [[100.0, 200.0, 250.0], [100.0, 200.0, 250.0]],
            "orbits": {"altitude_km": [500.0, 36000.0]},
            "include": ["mode_verdicts", "conditions"],
        },
    },
}

CSV_REQUEST_EXAMPLE = "Ix,Iy,Iz,altitude_km\n100,200,250,500\n100,190,95,500\n50,100,200,500\n"
CSV_RESPONSE_EXAMPLE = (
    "kx,ky,kz,pitch_frequency_rad_s,roll_yaw_fast_frequency_rad_s,roll_yaw_slow_frequency_rad_s,stability_margin,"
    "region_id,verdict,nearest_boundary,error\n"
    "0.5,0.75,0.4,0.0012124205196619108,0.0019639083692514834,0.0007639232334487397,0.17677669529663687,1,stable,"
    "kz_zero,\n"
    "-0.95,-0.02631578947368421,0.9473684210526315,0.00186587581019543,0.0010051720700871925,0.00038537620637418217,"
    "0.02607551977936344,2,stable,stability_curve,\n"
    ",,,,,,,,,,\"inertia_kg_m2[2] violates the triangle inequality: Ix + Iy = 150 < Iz = 200\"\n"
)

Column = list[float | None]
Labels = list[str | None]


class BatchColumns(ResponseModel):
    """Equal-length columns, one entry per row; null on an error row (and where the description says)."""

    kx: Column = Field(description="Kx = (Iz - Iy) / Ix (dimensionless).")
    ky: Column = Field(description="Ky = (Iz - Ix) / Iy (dimensionless).")
    kz: Column = Field(description="Kz = (Iy - Ix) / Iz (dimensionless).")
    ix_kg_m2: Column | None = Field(None, description="Ix as given (kg m^2); include inertia.")
    iy_kg_m2: Column | None = Field(None, description="Iy as given (kg m^2); include inertia.")
    iz_kg_m2: Column | None = Field(None, description="Iz as given (kg m^2); include inertia.")
    mean_motion_rad_s: Column | None = Field(None, description="Mean motion n of the row's orbit (rad/s); include mean_motion.")
    pitch_frequency_rad_s: Column = Field(
        description="Pitch frequency |Im lambda| (rad/s), 0 if it does not oscillate (as /v1/stability's modes)."
    )
    roll_yaw_fast_frequency_rad_s: Column = Field(description="Fast roll-yaw frequency (rad/s), 0 if none.")
    roll_yaw_slow_frequency_rad_s: Column = Field(description="Slow roll-yaw frequency (rad/s), 0 if none.")
    pitch_growth_rate_1_s: Column | None = Field(None, description="Pitch divergence rate |Re lambda| (1/s); include growth_rates.")
    roll_yaw_fast_growth_rate_1_s: Column | None = Field(None, description="Fast roll-yaw divergence rate (1/s).")
    roll_yaw_slow_growth_rate_1_s: Column | None = Field(None, description="Slow roll-yaw divergence rate (1/s).")
    stability_margin: Column = Field(
        description=(
            "Signed distance in the Kx-Ky plane to the nearest stability boundary (dimensionless): + for a stable "
            "design, - for an unstable one, 0 on a boundary."
        )
    )
    condition_pitch: Column | None = Field(None, description="Kz (dimensionless); include conditions.")
    condition_roll_yaw_product: Column | None = Field(None, description="Kx Ky (dimensionless).")
    condition_roll_yaw_sum: Column | None = Field(None, description="1 + 3Ky + KxKy (dimensionless).")
    condition_roll_yaw_discriminant: Column | None = Field(
        None, description="(1 + 3Ky + KxKy)^2 - 16 KxKy (dimensionless)."
    )
    region_id: list[int | None] = Field(description="Region 1-8 of the diagram, 0 on a boundary (code).")
    verdict: Labels = Field(description="stable, neutral or unstable.")
    pitch_verdict: Labels | None = Field(None, description="Verdict of pitch; include mode_verdicts.")
    roll_yaw_verdict: Labels | None = Field(None, description="Verdict of roll-yaw; include mode_verdicts.")
    nearest_boundary: Labels = Field(description="Key of the nearest boundary (boundary_names).")
    error: Labels = Field(description="null, or why the row is not a physical design.")


class BatchRowError(ResponseModel):
    row: int = Field(description="Row index, from 0 (count).")
    message: str = Field(description="Why the row was not answered.")


class BatchStabilityResponse(ResponseModel):
    conventions: Conventions = Field(description="Conventions used.")
    model: str = Field(description="gravity_gradient.")
    rows: int = Field(description="Number of rows (count).")
    valid_rows: int = Field(description="Rows answered (count).")
    error_rows: int = Field(description="Rows with an error (count).")
    orbit: OrbitOut | None = Field(description="The orbit of every row; null with per-row orbits.")
    boundary_tol: float = Field(description="Half-width of a boundary (dimensionless).")
    region_names: dict[str, str] = Field(description="Region id (code) -> name.")
    boundary_names: dict[str, str] = Field(description="Boundary key -> its equation.")
    units: dict[str, str] = Field(description="Unit of each column.")
    columns: BatchColumns = Field(description="The results, one entry per row.")
    errors: list[BatchRowError] = Field(description="The error rows and their messages.")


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


def _show(value) -> str:
    text = orjson.dumps(value, default=str).decode() if not isinstance(value, float) else f"{value:g}"
    return text if len(text) <= 60 else text[:57] + "..."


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


def _rows_array(rows, name, max_rows, may_hold_bools) -> np.ndarray:
    """(N, 3) float array from a JSON list of rows, or a 422 naming the first bad rows."""
    if not isinstance(rows, list):
        invalid([(name, f"must be a list of [Ix, Iy, Iz] rows (kg m^2), found {_show(rows)}")])
    if not rows:
        invalid([(name, "must have at least 1 row, found 0")])
    if len(rows) > max_rows:
        raise LimitExceededError(f"{name} has {len(rows)} rows; the limit is {max_rows} (GG_MAX_BATCH_ROWS)",
                                 field=name)
    try:
        a = np.array(rows)
        ok = a.ndim == 2 and a.shape[1] == 3 and a.dtype.kind in "fiu"
    except (ValueError, TypeError, OverflowError):
        ok = False
    if not ok or may_hold_bools:
        bad = []
        for i, row in enumerate(rows):
            if not isinstance(row, list) or len(row) != 3:
                bad.append((f"{name}[{i}]", f"must be [Ix, Iy, Iz], three numbers (kg m^2); found {_show(row)}"))
            else:
                bad += [(f"{name}[{i}][{j}]", f"must be a number, found {_show(v)}")
                        for j, v in enumerate(row) if not _is_number(v)]
            if len(bad) >= 5:
                break
        if bad:
            invalid(bad)
        a = np.array(rows, dtype=float)
    return a.astype(float, copy=False)


def _column_array(values, name, n_rows, may_hold_bools) -> np.ndarray:
    if not isinstance(values, list):
        invalid([(name, f"must be a list of numbers, one per row, found {_show(values)}")])
    if len(values) != n_rows:
        invalid([(name, f"must have one value per row of inertia_kg_m2: expected {n_rows}, found {len(values)}")])
    try:
        a = np.array(values)
        ok = a.ndim == 1 and a.dtype.kind in "fiu"
    except (ValueError, TypeError, OverflowError):
        ok = False
    if not ok or may_hold_bools:
        bad = [(f"{name}[{i}]", f"must be a number, found {_show(v)}") for i, v in enumerate(values)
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
        invalid([(where, f"must be a list of names from {', '.join(INCLUDE)}; found {_show(value)}")])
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


def per_row_orbits(size: str, values: np.ndarray, mu_km3_s2: float, body_radius_km: float, where: str):
    """Mean motion per row (rad/s) as core.orbit.circular_orbit computes it, with the rows that are not a
    circular orbit outside the body: (n, bad mask, {row: message})."""
    mu, rb = mu_km3_s2 * KM3, body_radius_km * KM
    v = values
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        in_range = np.isfinite(v) & (v > 0) & (v <= SIZE_LIMITS[size])
        if size == "altitude_km":
            radius = rb + v * KM
        elif size == "radius_km":
            radius = v * KM
        elif size == "period_s":
            radius = (mu * (v / (2.0 * math.pi)) ** 2) ** (1.0 / 3.0)
        else:
            radius = (mu / v**2) ** (1.0 / 3.0)
        bad = ~in_range | ~(radius > rb)
        n = np.sqrt(mu / radius**3)
    messages = {}
    for i in np.flatnonzero(bad):
        x = float(v[i])
        if not in_range[i]:
            messages[int(i)] = f"{where}[{i}] must be > 0 and <= {SIZE_LIMITS[size]:g}, found {x:g}"
        else:
            messages[int(i)] = (f"{where}[{i}] = {x:g} puts the orbit radius {radius[i] / KM:.10g} km inside the "
                                f"central body (body_radius_km = {body_radius_km:.10g})")
    return np.where(bad, 1.0, n), bad, messages


def _check_finite(a: np.ndarray, names, csv: bool) -> None:
    bad = ~np.isfinite(a)
    if np.any(bad):
        items = []
        for i, j in np.argwhere(bad)[:5].tolist():
            if csv:
                items.append((f"row {i}", f"row {i} (line {i + 2}), column {names[j]}: must be a finite number, "
                                          f"found {a[i, j]}"))
            else:
                items.append((f"inertia_kg_m2[{i}][{j}]", f"must be a finite number, found {a[i, j]}"))
        invalid(items)


def _magnitude_errors(a: np.ndarray) -> dict:
    """Rows with a moment beyond MAX_INERTIA_KG_M2 (the single-design limit), as row errors."""
    out = {}
    for i, j in np.argwhere(np.abs(a) > MAX_INERTIA_KG_M2):
        if int(i) not in out:
            out[int(i)] = (f"inertia_kg_m2[{i}][{j}] must be at most {MAX_INERTIA_KG_M2:g} kg m^2 in magnitude, "
                           f"found {a[i, j]:g}")
    return out


def parse_json(body: bytes, query: dict, settings) -> BatchInput:
    if query:
        invalid([(None, f"query parameters ({', '.join(query)}) apply to CSV bodies; with JSON give orbit or "
                        "orbits and include in the body")])
    try:
        data = orjson.loads(body)
    except orjson.JSONDecodeError as e:
        invalid([(None, f"the request body is not valid JSON: {e}")])
    if not isinstance(data, dict):
        invalid([(None, "the request body must be a JSON object sent with Content-Type: application/json, or CSV "
                        "sent with Content-Type: text/csv")])
    raw = [{"type": "extra_forbidden", "loc": (k,), "input": None} for k in data if k not in BatchStabilityRequest.model_fields]
    if "inertia_kg_m2" not in data:
        raw.append({"type": "missing", "loc": ("inertia_kg_m2",), "input": None})
    items = _pydantic_items(raw)
    if (data.get("orbit") is None) == (data.get("orbits") is None):
        found = "both" if data.get("orbit") is not None else "neither"
        items.append((None, f"give orbit (one for every row) or orbits (one per row); found {found}"))
    if items:
        invalid(items)
    include = _include(data.get("include"), "include")
    may_hold_bools = b"true" in body or b"false" in body
    inertias = _rows_array(data["inertia_kg_m2"], "inertia_kg_m2", settings.max_batch_rows, may_hold_bools)
    _check_finite(inertias, ("Ix", "Iy", "Iz"), csv=False)
    if data.get("orbit") is not None:
        orbit = _single_orbit(data["orbit"], "orbit")
        return BatchInput(inertias, orbit.mean_motion_rad_s, orbit, None, {}, include, "json")
    orbits = data["orbits"]
    if not isinstance(orbits, dict):
        invalid([("orbits", f"must be an object with one size array (altitude_km, radius_km, period_s or "
                            f"mean_motion_rad_s), found {_show(orbits)}")])
    raw = [{"type": "extra_forbidden", "loc": (k,), "input": None} for k in orbits if k not in BatchOrbitsIn.model_fields]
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
    return BatchInput(inertias, n, None, bad, messages, include, "json")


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
            for name, cell in zip(names, cells):
                try:
                    row.append(float(cell))
                except ValueError:
                    problems.append((f"row {r}", f"row {r} (line {first_line + r}), column {name}: cannot read "
                                                 f"{cell.strip()[:40]!r} as a number"))
                    break
            out.append(row)
        if len(problems) >= 5:
            break
    if problems:
        invalid(problems)
    return np.array(out, dtype=float)


def parse_csv(body: bytes, query: dict, settings) -> BatchInput:
    unknown = [k for k in query if k not in ORBIT_QUERY + ("include",)]
    if unknown:
        invalid([(k, f"is not a known query parameter; allowed are {', '.join(ORBIT_QUERY + ('include',))}")
                 for k in unknown])
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as e:
        invalid([(None, f"the CSV body is not UTF-8 text ({e.reason} at byte {e.start})")])
    text = text.lstrip("\ufeff").replace("\r\n", "\n").strip()
    header, _, data = text.partition("\n")
    names = [h.strip() for h in header.split(",")]
    lower = [h.lower().removesuffix("_kg_m2") for h in names]
    if lower[:3] != ["ix", "iy", "iz"] or len(names) > 4 or (len(names) == 4 and lower[3] not in CIRCULAR_SIZES):
        invalid([("header", "the first line must be the header Ix,Iy,Iz or Ix,Iy,Iz,<orbit size> with the size one "
                            f"of {', '.join(CIRCULAR_SIZES)}; found {header[:80]!r}")])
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
    a = a.astype(float, copy=False)
    _check_finite(a, names, csv=True)
    include = _include(query.get("include"), "include")
    given = {}
    for k in ORBIT_QUERY:
        if k in query:
            try:
                given[k] = float(query[k])
            except ValueError:
                invalid([(k, f"must be a number, found {query[k]!r}")])
    inertias = np.ascontiguousarray(a[:, :3])
    if width == 3:
        sizes = [k for k in CIRCULAR_SIZES if k in given]
        if len(sizes) != 1:
            invalid([(None, "give the orbit: a fourth CSV column (altitude_km, radius_km, period_s or "
                            "mean_motion_rad_s) or exactly one of them as a query parameter, e.g. "
                            f"?altitude_km=500; found {', '.join(sizes) or 'none'}")])
        orbit = _single_orbit(given, None)
        return BatchInput(inertias, orbit.mean_motion_rad_s, orbit, None, {}, include, "csv")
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
    return BatchInput(inertias, n, None, bad, messages, include, "csv")


# --- computing and writing ----------------------------------------------------------------------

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


def compute(inp: BatchInput) -> BatchResult:
    """core.batch_stability over the rows, merged with the per-row orbit and magnitude errors."""
    res = batch_stability(inp.inertias, inp.mean_motion_rad_s, max_rows=None)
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
        a = np.array(a, dtype=float)  # a contiguous copy
        if nan_rows:
            a[bad] = np.nan
        return a

    freq = np.where(np.isnan(res.frequencies_rad_s), 0.0, res.frequencies_rad_s)  # /v1/stability: 0 if none
    d = res.boundary_distance
    margin = np.where(res.verdict == 0, d, np.where(res.verdict == 1, 0.0, -d))
    numeric = {"kx": col(res.k[:, 0]), "ky": col(res.k[:, 1]), "kz": col(res.k[:, 2])}
    if "inertia" in inp.include:
        for j, name in enumerate(("ix_kg_m2", "iy_kg_m2", "iz_kg_m2")):
            numeric[name] = np.ascontiguousarray(inp.inertias[:, j])
    if "mean_motion" in inp.include:
        numeric["mean_motion_rad_s"] = col(np.broadcast_to(inp.mean_motion_rad_s, (res.valid.size,)))
    for j, m in enumerate(MODE_NAMES):
        numeric[f"{m}_frequency_rad_s"] = col(freq[:, j])
    if "growth_rates" in inp.include:
        for j, m in enumerate(MODE_NAMES):
            numeric[f"{m}_growth_rate_1_s"] = col(res.growth_rates_1_s[:, j])
    numeric["stability_margin"] = col(margin)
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
        orbit=inp.orbit, tol=res.tol,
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
    names = column_names(result.include)
    return {
        "conventions": CONVENTIONS,
        "model": "gravity_gradient",
        "rows": result.rows,
        "valid_rows": int(result.valid.sum()),
        "error_rows": len(result.errors),
        "orbit": OrbitOut.from_core(result.orbit).model_dump(mode="json") if result.orbit is not None else None,
        "boundary_tol": result.tol,
        "region_names": {str(k): v for k, v in REGION_NAMES.items()},
        "boundary_names": dict(zip(BOUNDARY_KEYS, BOUNDARY_NAMES)),
        "units": {name: UNITS[name] for name in names},
        "columns": {name: columns[name] for name in names},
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
    # every combination of region (0-8), verdicts and nearest boundary, as ",<region>,<verdict>,...,<nearest>,"
    mode = "mode_verdicts" in result.include
    v = [x.encode() for x in VERDICTS]
    b = [x.encode() for x in BOUNDARY_KEYS]
    nv, nb = len(VERDICTS), len(BOUNDARY_KEYS)
    codes = ((result.region_id.astype(np.int64) * nv + result.verdict) * nv + result.pitch) * nv + result.roll_yaw
    codes = codes * nb + result.nearest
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
        parts = [str(region).encode(), v[verdict]] + ([v[p], v[ry]] if mode else []) + [b[near]]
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
