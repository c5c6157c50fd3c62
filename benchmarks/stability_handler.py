"""In-process cost of the /v1/stability handler: its body validation plus the endpoint, calls in sequence.

    .venv/bin/python benchmarks/stability_handler.py [--calls 20000] [--root CHECKOUT]

No server and no sockets: what one request costs the handler alone, for the fixed design of
benchmarks/load.py and for a new design per call. --root imports app/ and core/ from another checkout
(e.g. `git worktree add /tmp/before <commit>`), so two commits are compared by the same script; run them
alternately, a few times each, and compare the minima (these machines are shared). The server's figure
is benchmarks/load.py's: in the server the same code costs about 1.4-2x more.
"""

import argparse
import asyncio
import random
import sys
import time
from pathlib import Path

FIXED = b'{"inertia_kg_m2": [100.0, 200.0, 250.0], "orbit": {"altitude_km": 500.0}}'


def new_designs(count: int, seed: int = 1) -> list[bytes]:
    """Bodies as benchmarks/load.py's stability-new writes them (all in region 1)."""
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        ix = 100 + 100 * rng.random()
        iy = ix + 10 + 90 * rng.random()
        iz = iy + ix * (0.1 + 0.8 * rng.random())
        h = 300 + 1000 * rng.random()
        body = f'{{"inertia_kg_m2": [{ix:.17g}, {iy:.17g}, {iz:.17g}], "orbit": {{"altitude_km": {h:.17g}}}}}'
        out.append(body.encode())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=20000)
    ap.add_argument("--root", default=str(Path(__file__).resolve().parents[1]),
                    help="checkout to import app/ and core/ from (default: this one)")
    args = ap.parse_args(argv)
    sys.path.insert(0, args.root)
    from app.routers.stability import stability
    from app.schemas.stability import StabilityRequest

    async def run(bodies):
        for body in bodies:
            await stability(StabilityRequest.model_validate_json(body))

    cases = {"fixed design": [FIXED] * args.calls, "a new design per call": new_designs(args.calls)}
    asyncio.run(run(cases["fixed design"][:2000]))  # warm up
    for name, bodies in cases.items():
        t = time.perf_counter()
        asyncio.run(run(bodies))
        print(f"{name:<24} {(time.perf_counter() - t) / len(bodies) * 1e6:7.1f} us per call ({args.root})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
