"""The compiled integrator's cost per step attempt against another checkout's, interleaved in one process.

Run from the repository root:  .venv/bin/python benchmarks/kernel_ab.py --root /path/to/other/checkout

Copies the other checkout's core/integrators/kernels.py and dop853_tableau.py into a temporary package (so
both compile side by side; its own numba cache there), then times the plain rigid body (inertia (100, 200,
250) kg m^2, 500 km circular, 1 deg initial angles, 100 orbits, rtol 1e-10, 2 samples: the integration
alone) with each, alternating which goes first, and prints the best time per attempt of each and the ratio.
Interleaving in one process cancels most of a shared machine's drift, which separate runs of
benchmarks/simulate.py do not. Both must take the same steps (checked).
"""

import argparse
import importlib
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from core.integrators import kernels as this  # noqa: E402
from core.integrators.metrics_vector import new_metrics  # noqa: E402
from core.orbit import circular_orbit  # noqa: E402
from core.simulation.nonlinear import prepare_run  # noqa: E402


def other_kernels(root: Path, tmp: Path):
    package = tmp / "other_integrators"
    package.mkdir()
    (package / "__init__.py").write_text("")
    for name in ("kernels.py", "dop853_tableau.py", "clock.py"):
        source = root / "core" / "integrators" / name
        if source.exists():
            shutil.copy(source, package / name)
    sys.path.insert(0, str(tmp))
    return importlib.import_module("other_integrators.kernels")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, required=True, help="the other checkout (e.g. main)")
    ap.add_argument("--rounds", type=int, default=2000, help="interleaved runs of each (count)")
    args = ap.parse_args(argv)
    orbit = circular_orbit(altitude_m=500e3)
    t = np.array([0.0, 100 * orbit.period_s])
    prep = prepare_run([100, 200, 250], orbit, np.radians([1, 1, 1]), [0, 0, 0], t, "gravity_gradient", 1e-10,
                       10**7)
    tau = t * orbit.mean_motion_rad_s
    x, terms, plates = this.no_extensions()
    with tempfile.TemporaryDirectory() as tmp:
        other = other_kernels(args.root.resolve(), Path(tmp))

        def run(k):
            head = (prep.params, prep.y0, tau, prep.rtol, prep.rtol, prep.max_steps)
            with_deadline = k.integrate.py_func.__code__.co_argcount == 13
            return k.integrate(*head, *((math.inf,) if with_deadline else ()), True, np.empty((2, 7)),
                               new_metrics(), x, terms, plates)

        a, b = run(other), run(this)
        assert a[1:5] == b[1:5], (a, b)
        attempts = a[3] + a[4]
        best = {"other": math.inf, "this": math.inf}
        for i in range(args.rounds):
            for name in (("other", "this") if i % 2 else ("this", "other")):
                k = other if name == "other" else this
                t0 = time.perf_counter()
                run(k)
                best[name] = min(best[name], (time.perf_counter() - t0) / attempts)
    print(f"{attempts} attempts per run; best of {args.rounds} interleaved: {args.root} {best['other'] * 1e9:.1f} "
          f"ns/attempt, this checkout {best['this'] * 1e9:.1f} ns/attempt, ratio {best['this'] / best['other']:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
