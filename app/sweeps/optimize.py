"""A design optimisation as a job on the sweep backends: pymoo's NSGA-II, one generation at a time.

The runner (app.sweeps.runner) hands a job of kind ``optimize`` to :func:`execute_optimization`. Each
generation pymoo asks for a population (ask), the population is cut into chunks that the backend
evaluates (core.design.evaluate_rows in the workers; app.sweeps.tasks), each chunk is stored as it
completes (its inputs are [generation, design vector], its metrics core.design.EVALUATION_COLUMNS), and
pymoo is told the objectives and the constraint violation (tell). Nothing depends on the clock or on the
order chunks finish in: a row's numbers depend on its design vector alone, and pymoo's generator is
seeded, so a request and seed give the same evaluations, and the same front, on any backend.

A turn cut short (a cancel, a yield to another key's job, a server stopping) loses nothing: the next
turn replays the optimiser from the seed, takes every stored chunk whose inputs are the ones asked for
again instead of evaluating it, and goes on from the first one missing.
"""

import csv
import io
import math
import time

import numpy as np
import pyarrow as pa
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.evaluator import Evaluator
from pymoo.core.problem import Problem
from pymoo.problems.static import StaticProblem

from core.design import COL, EVALUATION_COLUMNS, MAXIMISED, design_parts, non_dominated, stability_margins
from core.stability.classification import REGION_NAMES, VERDICTS

from ..arrow_io import BatchStreamWriter, column_array
from ..cost import settling_run_work, sweep_chunk_runs
from ..design_problem import design_problem
from ..magnetics import magnetics_spec
from ..schemas.mass_model import part_spec
from ..schemas.optimize import OptimizeRequest
from .planning import CHUNK_SLICE_FRACTION
from .store import Chunk

KIND = "optimize"
NOT_FINITE_OBJECTIVE = 1e300
"""An infinite or undefined objective (an infeasible design's) is told to pymoo as this: its ranking
of infeasible designs goes by the constraint violation first, and its crowding distances stay finite."""


def algorithm_name() -> str:
    import pymoo

    return f"NSGA-II (pymoo {pymoo.__version__})"


def job_meta(req: OptimizeRequest) -> dict:
    """What the evaluations table and the result need to know (stored with the job)."""
    variables = [n for n, r in req.variables if r is not None]
    return {"variables": variables, "objectives": list(req.objectives),
            "population": req.algorithm.population, "generations": req.algorithm.generations}


def parallelism(backend) -> int:
    """Chunks a backend runs at once (count): its workers, or a Dask cluster's threads."""
    if backend.name == "dask":
        return backend._threads()
    return int(getattr(backend, "workers", 1) or 1) if backend.name == "local" else 1


EVALUATION_WORK_S = 4e-6
"""Wall time of one unit of a settling run's estimated work (app.cost.settling_run_work) with the rest of an
evaluation (s; benchmarks/optimize_magnetics.py measured 3 to 4.3 us on a loaded 2-core machine)."""


def chunks_per_generation(problem, population: int, parallel: int, settings) -> int:
    """Chunks a generation is cut into (count): two per chunk the backend runs at once, and more when the settling
    runs (problems with magnetics) would make a chunk longer than CHUNK_SLICE_FRACTION of GG_SWEEP_SLICE_S, so that
    a cancel or another key's turn does not wait on a long chunk (a row depends on its design alone: the cut does
    not change the numbers)."""
    parts = 2 * parallel
    if problem.magnetics is not None and problem.needs_settling:
        run_s = settling_run_work(problem)["work"] * EVALUATION_WORK_S
        per_chunk = sweep_chunk_runs(run_s, CHUNK_SLICE_FRACTION * settings.sweep_slice_s, population)
        parts = max(parts, math.ceil(population / per_chunk))
    return parts


def _bounds(start: int, size: int, parts: int) -> list[tuple[int, int]]:
    step = max(1, math.ceil(size / max(1, parts)))
    return [(s, min(s + step, start + size)) for s in range(start, start + size, step)]


def execute_optimization(service, job) -> None:
    """Run (or resume) one optimisation job to its end, or to the end of its turn (see the module docstring)."""
    store = service.store
    req = OptimizeRequest.model_validate(job.spec)
    problem = design_problem(req)
    backend = service._get_backend()
    store.update(job.id, state="running", started_at=job.started_at or time.time(), backend=backend.describe())
    nvar, width = len(problem.variables), len(EVALUATION_COLUMNS)
    stored = {c.idx: c for c in store.iter_chunks(job.id, nvar + 1, width, done_only=True)}
    pm = Problem(n_var=nvar, n_obj=len(problem.objectives), n_ieq_constr=1, xl=np.array(problem.low, dtype=float),
                 xu=np.array(problem.high, dtype=float))
    algorithm = NSGA2(pop_size=req.algorithm.population)
    algorithm.setup(pm, termination=("n_gen", req.algorithm.generations), seed=req.algorithm.seed, verbose=False)
    stop, yielded, slice_s = service._turn(job)
    per_generation = chunks_per_generation(problem, req.algorithm.population, parallelism(backend), service.settings)
    inputs, rows = [], []
    idx = row0 = generation = 0
    started, counted = time.monotonic(), [0]
    replaying = True
    while algorithm.has_next():
        pop = algorithm.ask()
        x = np.asarray(pop.get("X"), dtype=float)
        xin = np.hstack([np.full((x.shape[0], 1), float(generation)), x])
        results: dict[int, np.ndarray] = {}
        new = []
        for s, e in _bounds(row0, x.shape[0], per_generation):
            block = np.ascontiguousarray(xin[s - row0:e - row0])
            c = stored.get(idx)
            if replaying and c is not None and (c.start, c.stop) == (s, e) and c.inputs.tobytes() == block.tobytes():
                results[idx] = c.metrics
            else:
                replaying = False
                new.append((idx, s, e, block))
            idx += 1
        if new:
            store.add_chunks(job.id, new, nvar + 1)
            sizes = {i: e - s for i, s, e, _ in new}

            def on_result(i, result, sizes=sizes, results=results):
                values, errors = result
                counted[0] += sizes[i]
                results[i] = values
                store.save_chunk(job.id, i, values, errors, counted[0] / max(time.monotonic() - started, 1e-9))

            tasks = [(i, {"task": "design", "idx": i, "problem": problem, "inputs": block}) for i, _, _, block in new]
            if not backend.run(tasks, stop, on_result):
                service._end_turn(job, yielded[0], counted[0], slice_s)
                return  # the server is stopping: the job stays 'running' and resumes at the next start
        m = np.vstack([results[i] for i in sorted(results)])
        f = np.array([problem.minimised(r) for r in m])
        f = np.where(np.isfinite(f), f, NOT_FINITE_OBJECTIVE)
        g = m[:, [COL["violation"]]]
        Evaluator().eval(StaticProblem(pm, F=f, G=g), pop)
        algorithm.tell(infills=pop)
        inputs.append(xin)
        rows.append(m)
        row0 += x.shape[0]
        generation += 1
    xs, ms = np.vstack(inputs), np.vstack(rows)
    result = optimisation_result(problem, xs, ms, generation, req.magnetics)
    store.update(job.id, state="done", finished_at=time.time(), summary=result, last_ran_at=time.time(),
                 runs_total=int(xs.shape[0]))
    service._idle_turns.pop(job.id, None)


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def damper_spec(damper) -> dict | None:
    """A core.gyrostat damper as /v1/stability's damper field takes it."""
    if damper is None:
        return None
    if damper.kind == "rate":
        return {"kind": "rate", "coefficients_n_m_s": [float(v) for v in damper.coefficients_n_m_s]}
    return {"kind": "spherical", "inertia_kg_m2": float(damper.inertia_kg_m2),
            "coefficient_n_m_s": float(damper.coefficient_n_m_s)}


def front_point(problem, i: int, xin: np.ndarray, row: np.ndarray, margin: float, magnetics_block=None) -> dict:
    """One design of the front with its certificate: its row's verdict and region, and the mass model, damper,
    wheel and magnetics its variables give (core.design.problem.design_parts, as the evaluation built them;
    magnetics_block the request's, app.magnetics.magnetics_spec)."""
    values = problem.values(xin[1:])
    hz = values["wheel_momentum_z_n_m_s"]
    region = None if hz != 0.0 or math.isnan(row[COL["region_id"]]) else int(row[COL["region_id"]])
    damper = problem.damper.damper(values["damper_coefficient_n_m_s"]) if problem.damper is not None else None
    constrained = dict.fromkeys(c.quantity for c in problem.constraints)
    return {
        "evaluation": int(i), "generation": int(xin[0]),
        "variables": {n: float(v) for n, v in zip(problem.variables, xin[1:], strict=True)},
        "objectives": {q: _num(row[COL[q]]) for q in problem.objectives},
        "constraints": {q: _num(row[COL[q]]) for q in constrained},
        "certificate": {
            "verdict": VERDICTS[int(row[COL["verdict"]])],
            "region": None if hz != 0.0 else {"id": region, "name": REGION_NAMES[region or 0]},
            "stability_margin": float(margin),
            "settling_time_s": _num(row[COL["settling_time_s"]]),
            "principal_moments_kg_m2": [float(v) for v in row[COL["inertia_x_kg_m2"]:COL["inertia_z_kg_m2"] + 1]],
            "wheel_momentum_n_m_s": [0.0, 0.0, float(hz)],
            "damper": damper_spec(damper),
            "mass_model": {"parts": [part_spec(p) for p in design_parts(problem, values)]},
            "magnetics": (None if magnetics_block is None
                          else magnetics_spec(magnetics_block, problem.rod_volume(values))),
        },
    }


def optimisation_result(problem, xs: np.ndarray, ms: np.ndarray, generations: int, magnetics_block=None) -> dict:
    """result of a finished optimisation: the front, the feasible designs no other evaluation dominates (by the
    first objective, then the next, then the evaluation), the best with one objective, and the counts."""
    feasible = np.flatnonzero(ms[:, COL["feasible"]] == 1.0)
    front = []
    if feasible.size:
        f = np.array([problem.minimised(ms[i]) for i in feasible])
        keep = non_dominated(f)
        chosen, fk = feasible[keep], f[keep]
        order = np.lexsort((chosen,) + tuple(fk[:, j] for j in reversed(range(fk.shape[1]))))
        rows = chosen[order]
        # the margin of the front's designs at once (the evaluations compute it only when it is asked for)
        margins = (ms[rows, COL["stability_margin"]] if problem.needs_margin
                   else stability_margins(ms[rows, COL["inertia_x_kg_m2"]:COL["inertia_z_kg_m2"] + 1]))
        front = [front_point(problem, int(r), xs[r], ms[r], m, magnetics_block)
                 for r, m in zip(rows, margins, strict=True)]
    return {
        "algorithm": algorithm_name(), "objectives": list(problem.objectives),
        "senses": {q: "max" if q in MAXIMISED else "min" for q in problem.objectives},
        "front": front, "best": front[0] if len(problem.objectives) == 1 and front else None,
        "evaluations": int(xs.shape[0]), "feasible_evaluations": int(feasible.size), "generations": int(generations),
    }


# --- the evaluations table ---------------------------------------------------------------------------------------

BOOLEAN = ("bounded", "feasible")


def table_columns(meta: dict) -> list[str]:
    return ["evaluation", "generation", *meta["variables"], *EVALUATION_COLUMNS, "error"]


def _cells(meta, chunk):
    errors = {int(i): m for i, m in (chunk.errors or [])}
    for r in range(chunk.stop - chunk.start):
        values = chunk.metrics[r]
        row: list = [chunk.start + r, int(chunk.inputs[r, 0]), *chunk.inputs[r, 1:].tolist()]
        for name, v in zip(EVALUATION_COLUMNS, values.tolist(), strict=True):
            if math.isnan(v):
                row.append(None)
            elif name in BOOLEAN:
                row.append(v == 1.0)
            elif name == "verdict":
                row.append(VERDICTS[int(v)])
            elif name == "region_id":
                row.append(int(v))
            else:
                row.append(v)
        row.append(errors.get(r))
        yield row


def csv_stream(meta: dict, chunks):
    """CSV bytes, a header then one block per chunk (evaluation order); floats in shortest round-trip form."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(table_columns(meta))
    yield buf.getvalue().encode()
    for chunk in chunks:
        buf.seek(0)
        buf.truncate()
        writer.writerows(["" if v is None else ("true" if v is True else "false" if v is False else v) for v in row]
                         for row in _cells(meta, chunk))
        yield buf.getvalue().encode()


def arrow_schema(meta: dict) -> pa.Schema:
    """evaluation, generation int64; the variables and quantities float64; verdict dictionary-encoded;
    region_id int64; bounded, feasible bool; error string."""
    fields = [pa.field("evaluation", pa.int64()), pa.field("generation", pa.int64())]
    fields += [pa.field(n, pa.float64()) for n in meta["variables"]]
    for name in EVALUATION_COLUMNS:
        kind = (pa.bool_() if name in BOOLEAN else pa.dictionary(pa.int8(), pa.string()) if name == "verdict"
                else pa.int64() if name == "region_id" else pa.float64())
        fields.append(pa.field(name, kind))
    return pa.schema(fields + [pa.field("error", pa.string())])


def chunk_batch(meta: dict, chunk, schema: pa.Schema) -> pa.RecordBatch:
    n = chunk.stop - chunk.start
    arrays = [pa.array(np.arange(chunk.start, chunk.stop, dtype=np.int64)),
              pa.array(chunk.inputs[:, 0].astype(np.int64))]
    arrays += [column_array(np.ascontiguousarray(chunk.inputs[:, j])) for j in range(1, chunk.inputs.shape[1])]
    verdicts = pa.array(list(VERDICTS), pa.string())
    for name in EVALUATION_COLUMNS:
        v = np.ascontiguousarray(chunk.metrics[:, COL[name]])
        missing = np.isnan(v)
        if name in BOOLEAN:
            arrays.append(pa.array(v == 1.0, mask=missing))
        elif name == "verdict":
            codes = np.where(missing, 0, v).astype(np.int8)
            arrays.append(pa.DictionaryArray.from_arrays(pa.array(codes, mask=missing), verdicts))
        elif name == "region_id":
            arrays.append(pa.array(np.where(missing, 0, v).astype(np.int64), mask=missing))
        else:
            arrays.append(column_array(v))
    errors: list = [None] * n
    for i, m in chunk.errors or []:
        errors[int(i)] = m
    arrays.append(pa.array(errors, pa.string()))
    return pa.RecordBatch.from_arrays(arrays, schema=schema)


def generations(chunks):
    """The chunks joined by generation (a chunk never spans two): how a backend cut a generation does not show."""
    group: list = []
    for chunk in chunks:
        if group and (chunk.inputs[0, 0] != group[0].inputs[0, 0] or chunk.start != group[-1].stop):
            yield _joined(group)
            group = []
        group.append(chunk)
    if group:
        yield _joined(group)


def _joined(group):
    if len(group) == 1:
        return group[0]
    errors = [[c.start - group[0].start + int(i), m] for c in group for i, m in (c.errors or [])]
    return Chunk(group[0].idx, group[0].start, group[-1].stop, np.vstack([c.inputs for c in group]),
                 np.vstack([c.metrics for c in group]), errors)


def arrow_stream(meta: dict, chunks):
    """Arrow IPC stream bytes: the schema, one record batch per generation, the end marker (the same bytes
    whichever backend evaluated it)."""
    schema = arrow_schema(meta)
    writer = BatchStreamWriter(schema)
    for chunk in generations(chunks):
        yield writer.write(chunk_batch(meta, chunk, schema))
    yield writer.close()
