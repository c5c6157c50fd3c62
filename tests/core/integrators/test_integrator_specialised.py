"""One compiled integrator per right-hand side (core.integrators.kernels, round 4 of issue 15).

References: kernels.rhs_full (every extension decided at run time, the arithmetic the
extended runs had before the specialisation) and sha256 digests of states computed by the
single generic integrator before it (commit db846a5). Every comparison is exact: the copies
run the same operations in the same order, so any difference is a bug, not round-off.
"""

import hashlib
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from core.disturbances import models as dist
from core.gyrostat.model import rate_damper, spherical_damper
from core.integrators import kernels
from core.integrators.metrics_vector import new_metrics
from core.orbit import circular_orbit, eccentric_orbit
from core.simulation import nonlinear
from core.simulation.inputs import DEFAULT_RTOL, sample_times

ROOT = Path(__file__).resolve().parents[3]
MOMENTS = np.array([100.0, 200.0, 250.0])  # kg m^2
CIRCULAR = circular_orbit(altitude_m=500e3)
ECCENTRIC = eccentric_orbit(eccentricity=0.05, perigee_altitude_m=500e3)
ALPHA0 = np.radians([5.0, -3.0, 4.0])
DISTURBANCES = [
    dist.constant_torque([1e-6, 0.0, 2e-6]),
    dist.harmonic_torque(2, [1e-6, 0, 0], [0, 1e-6, 0]),
    dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[1.0, 2.0, 1.0], cp_offset_m=[0.05, 0.0, 0.02]),
    dist.magnetic_dipole_torque([0.1, 0.0, 0.0], inclination_rad=1.0),
]
CASES = {
    # name: (orbit, extensions, the copy that must run it, sha256[:16] of the stored states). The three circular
    # runs with DISTURBANCES (an aerodynamic box) were pinned again when the loop began to hold each plate's side
    # over a step and end a step where a face turns edge-on (core.integrators.switching): their states moved by at
    # most 5e-10 (the kinked runs' 320, 47 and 256 rejected steps became 0, 44 and 19), and
    # tests/core/integrators/test_plate_switching.py checks such runs against a reference
    "plain": (CIRCULAR, {}, kernels.KIND_PLAIN, "f4132f38985410d9"),
    "plain-eccentric": (ECCENTRIC, {}, kernels.KIND_PLAIN, "2d0350c0e7447d71"),
    "wheel": (CIRCULAR, {"wheel_momentum_n_m_s": [0.0, 0.0, 0.02]}, kernels.KIND_GYROSTAT, "89d32190328d0b8d"),
    "wheel-any-axis": (CIRCULAR, {"wheel_momentum_n_m_s": [0.01, -0.02, 0.03]}, kernels.KIND_GYROSTAT,
                       "65a5d8f0d0280f34"),
    "rate-damper": (CIRCULAR, {"damper": rate_damper([0.3, 0.2, 0.1])}, kernels.KIND_GYROSTAT, "5f04108e50c8531e"),
    "eccentric-wheel-rate": (ECCENTRIC, {"wheel_momentum_n_m_s": [0.0, 0.01, 0.02],
                                         "damper": rate_damper([0.3, 0.3, 0.3])}, kernels.KIND_GYROSTAT,
                             "d8581762d4339117"),
    "sphere": (CIRCULAR, {"damper": spherical_damper(20.0, 0.5)}, kernels.KIND_GYROSTAT, "04b46a6919ff218d"),
    "wheel-sphere": (CIRCULAR, {"wheel_momentum_n_m_s": [0.0, 0.0, 0.02], "damper": spherical_damper(20.0, 0.5)},
                     kernels.KIND_GYROSTAT, "cb69c27d02a74650"),
    "eccentric-sphere": (ECCENTRIC, {"damper": spherical_damper(20.0, 0.5)}, kernels.KIND_GYROSTAT,
                         "c75839cfc394eb36"),
    "disturbances": (CIRCULAR, {"disturbances": DISTURBANCES}, kernels.KIND_FULL, "1be49a063f3b4e1f"),
    "rate-disturbances": (CIRCULAR, {"damper": rate_damper([0.3, 0.3, 0.3]), "disturbances": DISTURBANCES},
                          kernels.KIND_FULL, "904915ffd8c57039"),
    "sphere-disturbances": (CIRCULAR, {"wheel_momentum_n_m_s": [0.0, 0.0, 0.02],
                                       "damper": spherical_damper(20.0, 0.5), "disturbances": DISTURBANCES},
                            kernels.KIND_FULL, "a67a7834fa0b294d"),
    "eccentric-disturbances": (ECCENTRIC, {"disturbances": DISTURBANCES[:2]}, kernels.KIND_FULL,
                               "a23d378696033e94"),
}
COPIES = dict(zip(kernels.KINDS, kernels._INTEGRATORS, strict=True))


def _prepared(name):
    orbit, kw, _, _ = CASES[name]
    t = sample_times(10 * orbit.period_s, 2001)
    prep = nonlinear.prepare_run(MOMENTS, orbit, ALPHA0, [0, 0, 0], t, "gravity_gradient", DEFAULT_RTOL,
                                 nonlinear.MAX_STEPS, **kw)
    ext = (prep.ext.ext, prep.ext.terms, prep.ext.plates) if prep.ext else kernels.no_extensions()
    return prep, t * orbit.mean_motion_rad_s, ext


def _run(integrator, prep, tau, ext, store=True):
    y_out = np.zeros((tau.size if store else 1, prep.y0.size))
    metrics = new_metrics(0.01, 0.9 * tau[-1])
    out = integrator(prep.params, prep.y0, tau, prep.rtol, prep.rtol, prep.max_steps, math.inf, store, y_out, metrics,
                     *ext)
    return out, y_out, metrics


def _digest(a):
    return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()[:16]


@pytest.mark.parametrize("name", CASES)
def test_each_run_goes_to_the_copy_of_its_kind(name):
    _, _, ext = _prepared(name)
    assert kernels.rhs_kind(ext[0]) == CASES[name][2]


@pytest.mark.parametrize("name", CASES)
def test_states_are_bit_for_bit_those_of_the_generic_integrator_before(name):
    prep, tau, ext = _prepared(name)
    (status, samples, *_), y, _ = _run(kernels.integrate, prep, tau, ext)
    assert status == kernels.STATUS_DONE and samples == tau.size
    assert _digest(y) == CASES[name][3]


@pytest.mark.parametrize("name", ["plain", "wheel", "eccentric-wheel-rate", "sphere", "eccentric-sphere"])
def test_the_generic_copy_gives_the_specialised_copy_bit_for_bit(name):
    # integrate_full decides every term at run time (rhs_full): the copy made for the kind must
    # give the same states and metrics, in both output modes
    prep, tau, ext = _prepared(name)
    for store in (True, False):
        special = _run(COPIES[CASES[name][2]], prep, tau, ext, store)
        generic = _run(kernels.integrate_full, prep, tau, ext, store)
        assert special[0] == generic[0]
        assert np.array_equal(special[1], generic[1]) and np.array_equal(special[2], generic[2], equal_nan=True)


unit = st.floats(-1.0, 1.0, allow_nan=False)
rate = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(q=st.lists(unit, min_size=4, max_size=4).filter(lambda v: sum(x * x for x in v) > 1e-3),
       w=st.lists(rate, min_size=3, max_size=3), s=st.lists(rate, min_size=3, max_size=3),
       z=st.floats(-0.1, 0.1), tau=st.floats(0.0, 100.0), eccentric=st.booleans())
def test_specialised_right_hand_sides_are_rhs_full_bit_for_bit(q, w, s, z, tau, eccentric):
    for name in (("eccentric-wheel-rate", "eccentric-sphere") if eccentric else ("plain", "wheel", "sphere")):
        prep, _, (ext, terms, plates) = _prepared(name)
        y = np.array(q + w + ([z] if eccentric else []) + (s if name.endswith("sphere") else []))
        assert y.size == prep.y0.size
        want, got = np.full(y.size, np.nan), np.full(y.size, np.nan)
        kernels.rhs_full(tau, y, prep.params, ext, terms, plates, want)
        kind = CASES[name][2]
        if kind == kernels.KIND_PLAIN:
            kernels.rhs(tau, y, prep.params, got)
        else:
            kernels.rhs_gyrostat(tau, y, prep.params, ext, got)
        assert want.tobytes() == got.tobytes(), name


def test_every_copy_is_cached_under_a_key_the_same_in_every_process():
    # numba's cache key hashes the closure's cells: ints are the same in every process, a
    # dispatcher (a right-hand side captured by the closure) pickles with a per-process uuid
    # and would make every process compile anew
    assert len(COPIES) == len(kernels.KINDS) == 3
    for kind, copy in COPIES.items():
        cells = [c.cell_contents for c in copy.py_func.__closure__]
        assert cells == [kind] and all(type(c) is int for c in cells)
        assert type(copy._cache).__name__ == "FunctionCache"


FRESH_PROCESS = (
    "import core.simulation.nonlinear as nl; from core.integrators import kernels as k; nl.warm_up(); "
    "print(sum(k.integrate.stats.cache_hits.values()), sum(k.integrate.stats.cache_misses.values()))"
)


@pytest.mark.slow
def test_a_second_process_loads_the_integrators_from_the_cache(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"),
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    runs = [subprocess.run([sys.executable, "-c", FRESH_PROCESS], env=env, capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(2)]
    assert runs == [["0", "1"], ["1", "0"]]  # compiled once, then loaded
