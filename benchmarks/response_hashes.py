"""SHA-256 of the response bodies of the bulk benchmarks' requests (and variants), in process.

Run from the repository root, before and after a speed change; the two outputs must be identical:

    .venv/bin/python benchmarks/response_hashes.py [--rows 100000] > hashes.txt

Covers POST /v1/batch/stability with the 100,000 designs of benchmarks/batch_http.py in every body
format (JSON, CSV, Arrow, Parquet) answered in JSON, CSV and Arrow (Parquet answers carry a writer
version and are compared by their table instead), with every column group and with error rows and
per-row orbits; POST /v1/simulate with benchmarks/simulate_http.py's body in JSON, CSV and Arrow, and with
every extension of the compiled right-hand side (wheel, dampers, disturbances, eccentric orbit; the cases of
benchmarks/per_step.py, shortened), with their spec examples and the eccentric endpoints' spec examples; and the
single-design endpoints (/v1/stability, /v1/linear-model, /v1/torque) on every spec example of theirs, on
designs drawn over the K plane and its boundaries (both models, moments, tensors, wheels, dampers) and on
refused bodies, one digest of the statuses and bodies per group; and /v1/pointing-budget with its picture on
its examples without statistics (``--pointing-only``: those alone).
No server, no sockets: the ASGI app through starlette's TestClient, settings in a temporary directory.
"""

import argparse
import hashlib
import io
import sys
import tempfile
from pathlib import Path

import numpy as np
import orjson
import pyarrow as pa
import pyarrow.ipc as ipc
import pyarrow.parquet as pq

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.batch_http import designs  # noqa: E402
from benchmarks.simulate_http import BODY as SIMULATE_BODY  # noqa: E402

ARROW = "application/vnd.apache.arrow.stream"
PARQUET = "application/vnd.apache.parquet"
CSV = "text/csv"
JSON = "application/json"
INCLUDE = "mode_verdicts,growth_rates,conditions,mean_motion,inertia"


def arrow_body(columns: dict) -> bytes:
    table = pa.table(columns)
    sink = pa.BufferOutputStream()
    with ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    return sink.getvalue().to_pybytes()


def parquet_body(columns: dict) -> bytes:
    buf = io.BytesIO()
    pq.write_table(pa.table(columns), buf)
    return buf.getvalue()


def csv_text(columns: dict) -> bytes:
    a = np.column_stack(list(columns.values()))
    return (",".join(columns) + "\n").encode() + orjson.dumps(a, option=orjson.OPT_SERIALIZE_NUMPY)[2:-2].replace(
        b"],[", b"\n")


def digest(content: bytes, media: str) -> str:
    if media == PARQUET:  # the file names its writer; compare the table it holds
        t = pq.read_table(pa.BufferReader(content))
        content = arrow_body({n: t.column(n) for n in t.column_names}) + str(t.schema.metadata).encode()
    return f"{hashlib.sha256(content).hexdigest()} {len(content):>9}"


SINGLE_PATHS = ("/v1/stability", "/v1/linear-model", "/v1/torque")
MODEL_PATHS = ("/v1/simulate", "/v1/simulate/table", "/v1/eccentric/pitch-libration", "/v1/eccentric/stability-chart",
               "/v1/eccentric/linear-model")
"""Endpoints whose spec examples run the compiled integrators (the simulator's and the eccentric pitch's)."""


def model_bodies() -> list[tuple[str, str, dict | bytes]]:
    """(name, path, body) of the runs through every right-hand side of the compiled simulator."""
    from app.main import create_app
    from app.settings import Settings
    from benchmarks.per_step import CASES
    from tests.doc_examples import spec_examples

    out = []
    for name, extra in CASES.items():
        for orbit in ({"altitude_km": 500.0}, {"perigee_altitude_km": 500.0, "eccentricity": 0.01}):
            if extra and "eccentricity" in orbit:
                continue  # wheels, dampers and disturbances are simulated on circular orbits only
            body = {"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": orbit, "initial": {"alpha_deg": [5.0, 5.0, 5.0]},
                    "duration": {"orbits": 20}, "samples": 401, **extra}
            out.append((f"{name}, {'eccentric' if 'eccentricity' in orbit else 'circular'}", "/v1/simulate", body))
    spec = spec_examples(create_app(Settings(warm_up=False)).openapi())
    for ex in spec:
        for r in ex.requests:
            if r.path in MODEL_PATHS and r.body is not None:
                out.append((f"spec example {ex.id}", r.path, r.body))
    return out


def model_digests(client) -> list[tuple[str, str]]:
    """One digest per run of model_bodies (status and body)."""
    out = []
    for name, path, body in model_bodies():
        content = body if isinstance(body, bytes) else orjson.dumps(body)
        r = client.post(path, content=content, headers={"Content-Type": JSON})
        out.append((f"{path} {name}", digest(str(r.status_code).encode() + b" " + r.content, JSON)))
    return out


def single_design_bodies(seed: int = 7) -> dict[str, list]:
    """Groups of request bodies (dicts, or raw bytes sent as JSON) for the single-design endpoints."""
    from app.main import create_app
    from app.settings import Settings
    from core.body.inertia import moments_from_k
    from tests.doc_examples import spec_examples

    rng = np.random.default_rng(seed)
    grid = np.linspace(-1.0, 1.0, 9)
    kx, ky = (a.ravel() for a in np.meshgrid(grid, grid))
    kx = np.concatenate([kx, rng.uniform(-1, 1, 200), grid, grid, np.zeros(9)])
    ky = np.concatenate([ky, rng.uniform(-1, 1, 200), grid, -grid, grid])  # diagonals and the Kx = 0 axis
    with np.errstate(divide="ignore", invalid="ignore"):  # Ky = 1 has no body: dropped below
        ix, iy, iz = moments_from_k(kx, ky, 100.0)
    ok = np.isfinite(ix) & np.isfinite(iy) & np.isfinite(iz) & (ix > 0) & (iy > 0) & (iz > 0)
    moments = np.column_stack([ix, iy, iz])[ok]
    orbit = [{"altitude_km": float(h)} for h in rng.uniform(200, 36000, len(moments))]
    plain = [{"inertia_kg_m2": m.tolist(), "orbit": o} for m, o in zip(moments, orbit, strict=True)]
    torque_free = [{**b, "model": "torque_free"} for b in plain[::4]]
    tensors = []
    for m in moments[::5]:
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        tensors.append({"inertia_kg_m2": (q @ np.diag(m) @ q.T).tolist(), "orbit": {"altitude_km": 700.0}})
    integers = [{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}},
                {"inertia_kg_m2": [[100, 0, 0], [0, 200, 0], [0, 0, 250]], "orbit": {"period_s": 5400}}]
    gyro = [{"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "wheel_momentum_n_m_s": [0, 0, h]}
            for h in (-0.5, 0.02, 1.0)]
    gyro += [{"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "damper": d}
             for d in ({"kind": "rate", "coefficients_n_m_s": [0.01, 0.01, 0.01]},
                       {"kind": "spherical", "inertia_kg_m2": 0.5, "coefficient_n_m_s": 0.02})]
    refused = [b"", b"{", b"[]", b'{"inertia_kg_m2": [1, 1, 5], "orbit": {"altitude_km": 500}}',
               b'{"inertia_kg_m2": [100, 200, "NaN"], "orbit": {"altitude_km": 500}}',
               b'{"inertia_kg_m2": [100, -200, 250], "orbit": {"altitude_km": 500}}',
               b'{"inertia_kg_m2": [100, 200], "orbit": {"altitude_km": 500}}',
               b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": -5000}}',
               b'{"inertia_kg_m2": [[1, 2, 3], [0, 1, 0], [0, 0, 1]], "orbit": {"altitude_km": 500}}',
               b'{"inertia_kg_m2": [1e400, 200, 250], "orbit": {"altitude_km": 500}}',
               b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "model": "x"}']
    spec = spec_examples(create_app(Settings(warm_up=False)).openapi())
    examples = [r.body for ex in spec for r in ex.requests if r.path in SINGLE_PATHS and r.body is not None]
    return {"spec examples": examples, "plain": plain, "torque-free": torque_free, "tensors": tensors,
            "integers": integers, "wheel and dampers": gyro, "refused": refused}


def single_design_digests(client) -> list[tuple[str, str]]:
    """One digest per (endpoint, group) of the statuses and bodies the bodies get."""
    out = []
    for group, bodies in single_design_bodies().items():
        for path in SINGLE_PATHS:
            h, n = hashlib.sha256(), 0
            for body in bodies:
                content = body if isinstance(body, bytes) else orjson.dumps(body)
                if path == "/v1/torque" and isinstance(body, dict):
                    content = orjson.dumps({**body, "attitude": {"alpha_deg": [10.0, -20.0, 30.0]}})
                r = client.post(path, content=content, headers={"Content-Type": JSON})
                h.update(str(r.status_code).encode() + b" " + r.content + b"\n")
                n += 1
            out.append((f"{path} {group} ({n} bodies)", h.hexdigest()))
    return out


POINTING_PATHS = ("/v1/pointing-budget", "/v1/plots/pointing-budget")


def pointing_budget_digests(client) -> list[tuple[str, str]]:
    """One digest per pointing-budget endpoint of the statuses and bodies of its spec examples (without
    statistics), a few designs and refused bodies: the budget without statistics stays byte for byte."""
    from app.schemas.pointing_budget import POINTING_BUDGET_EXAMPLES

    leak = [{"kind": "constant_body", "torque_n_m": [0.0, 0.0, 1e-7]},
            {"kind": "harmonic_lvlh", "harmonic": 2, "cos_n_m": [1e-7, 0.0, 0.0], "sin_n_m": [0.0, 2e-8, 0.0]}]
    bodies = [v["value"] for _, v in sorted(POINTING_BUDGET_EXAMPLES.items()) if "statistics" not in v["value"]]
    bodies += [{"inertia_kg_m2": m, "orbit": {"altitude_km": 600.0}, "disturbances": leak}
               for m in ([100.0, 200.0, 250.0], [250.0, 200.0, 100.0], [[100.0, 5.0, 0.0], [5.0, 200.0, 0.0],
                                                                         [0.0, 0.0, 250.0]])]
    bodies += [{"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}, "disturbances": leak,
                "damper": {"kind": "rate", "coefficients_n_m_s": [0.05, 0.05, 0.05]}},
               {"inertia_kg_m2": [100.0, 200.0, 100.0], "orbit": {"altitude_km": 500.0}, "disturbances": leak}]
    refused = [b"{", b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "disturbances": [{}]}',
               b'{"inertia_kg_m2": [100, 200, 250], "orbit": {"altitude_km": 500}, "nonlinear_check": {"orbits": 0}}']
    out = []
    for path in POINTING_PATHS:
        h, n = hashlib.sha256(), 0
        for body in bodies + refused:
            content = body if isinstance(body, bytes) else orjson.dumps(body)
            r = client.post(path, content=content, headers={"Content-Type": JSON})
            h.update(str(r.status_code).encode() + b" " + r.content + b"\n")
            n += 1
        out.append((f"{path} ({n} bodies)", h.hexdigest()))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=100_000)
    ap.add_argument("--pointing-only", action="store_true", help="only the pointing-budget digests (seconds)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        from fastapi.testclient import TestClient

        from app.main import create_app
        from app.settings import Settings

        settings = Settings(sweeps_db_path=str(Path(tmp) / "sweeps.sqlite3"), max_batch_rows=max(args.rows, 100_000),
                            access_log=False)
        with TestClient(create_app(settings)) as client:
            if args.pointing_only:
                for name, h in pointing_budget_digests(client):
                    print(f"{h}  {name}")
                return 0
            inertias = designs(args.rows, 1)
            plain = {"Ix": inertias[:, 0], "Iy": inertias[:, 1], "Iz": inertias[:, 2]}
            bad = inertias.copy()
            bad[::97] = [1.0, 1.0, 5.0]  # not a physical body: error rows
            bad[5::101, 0] = 2e9  # beyond the single-design limit: error rows
            alt = np.linspace(300.0, 900.0, args.rows)
            alt[7::89] = -1.0  # out of range: per-row orbit errors
            rowwise = {"Ix": bad[:, 0], "Iy": bad[:, 1], "Iz": bad[:, 2], "altitude_km": alt}
            cases = []
            for name, query, cols, json_body in (
                ("plain", {"altitude_km": 500.0}, plain,
                 {"inertia_kg_m2": inertias, "orbit": {"altitude_km": 500.0}}),
                ("all columns, error rows, per-row orbits", {"include": INCLUDE}, rowwise,
                 {"inertia_kg_m2": bad, "orbits": {"altitude_km": alt}, "include": INCLUDE.split(",")}),
            ):
                bodies = {JSON: orjson.dumps(json_body, option=orjson.OPT_SERIALIZE_NUMPY), CSV: csv_text(cols),
                          ARROW: arrow_body(cols), PARQUET: parquet_body(cols)}
                for media_in, body in bodies.items():
                    for media_out in (JSON, CSV, ARROW, PARQUET):
                        r = client.post("/v1/batch/stability", content=body,
                                        params=None if media_in == JSON else query,
                                        headers={"Content-Type": media_in, "Accept": media_out})
                        assert r.status_code == 200, (name, media_in, media_out, r.text[:400])
                        cases.append((f"batch {name}: {media_in} -> {media_out}", digest(r.content, media_out)))
            for media in (JSON, CSV, ARROW):
                r = client.post("/v1/simulate", json=SIMULATE_BODY, headers={"Accept": media})
                assert r.status_code == 200, r.text[:400]
                cases.append((f"simulate 100 orbits: {media}", digest(r.content, media)))
            cases += model_digests(client)
            cases += single_design_digests(client)
            cases += pointing_budget_digests(client)
    for name, h in cases:
        print(f"{h}  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
