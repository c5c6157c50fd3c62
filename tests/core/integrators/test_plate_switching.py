"""The integrator ends a step where an aerodynamic plate turns edge-on to the flow, so DOP853 does not reject steps
over the kink of its projected area.

A plate's projected area |n.v| (two-sided) or max(0, n.v) (one-sided) has a kink in time where n.v = 0. The step
loop holds each plate's side over a step (the area sigma n.v, or n.v / 0 for a one-sided plate: smooth) and ends a
step over a root of n.v at the root, on the dense output (core.integrators.switching, as for hysteresis rods). The
results change within the tolerance, the rejected steps vanish.

Reference: scipy's solve_ivp DOP853 at rtol = atol = 1e-13 on kernels.rhs_full with the plates' tables as built
(no branch held: the projected area switches at each evaluation, the kinked model itself), from the same initial
state; its own error through the kinks, estimated by the same reference at 1e-12, is ~6e-11 in q and ~1.2e-10 in
w / n over the 5 orbits below.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from core.disturbances import models as dist
from core.gyrostat.model import rate_damper
from core.integrators import kernels, switching
from core.integrators.metrics_vector import new_metrics
from core.magnetics import hysteresis_rod, magnetic_field, magnetics
from core.orbit import circular_orbit
from core.simulation import nonlinear

ORBIT = circular_orbit(altitude_m=500e3)
N = ORBIT.mean_motion_rad_s
MOMENTS = np.array([100.0, 200.0, 250.0])  # kg m^2: benchmarks/per_step.py's body
DIPOLE = dist.magnetic_dipole_torque([0.1, 0.0, 0.0], inclination_rad=math.radians(57.3))
BOX = dist.aerodynamic_torque(density_kg_m3=1e-12, projected_areas_m2=[1.0, 2.0, 1.0], cp_offset_m=[0.05, 0.0, 0.02])
BENCHMARK = {"damper": rate_damper([0.003, 0.003, 0.003]), "disturbances": [BOX, DIPOLE]}
"""benchmarks/per_step.py's "rate damper + aero box + dipole" case (5 deg initial angles, at rest in LVLH): two of
the box's faces turn edge-on to the flow twice per libration period."""
ONE_SIDED = {"damper": rate_damper([0.003, 0.003, 0.003]), "disturbances": [DIPOLE, dist.aerodynamic_torque(
    density_kg_m3=1e-11, plates=[(1.0, [1, 0, 0], [0.1, 0.3, 0.05]), (0.5, [-1, 0, 0], [-0.1, 0.0, 0.2]),
                                 (2.0, [0, 0.3, 1], [0.0, -0.2, 0.1])])]}
"""One-sided plates: a pair of opposite faces (one wetted at a time) and a panel tilted towards the flow."""

AGREEMENT = {1e-10: 1e-8, 1e-12: 1e-9}
"""Largest difference from the reference (q up to sign, and w / n) at each rtol over 5 orbits. Measured on the
benchmark's case: 5e-10 in q and 1.9e-9 in w / n at 1e-10, 1e-11 and 1.6e-11 at 1e-12, the reference's own error
~6e-11 and ~1.2e-10: the bounds leave a margin of 5 at 1e-10 and of 8 at 1e-12 over the sum. A plate's side kept
to the end of the step over its root (the branch turned at step ends only) makes them differ by 1e-4 and 2e-5."""
REJECTED_PER_STEP_MAX = 0.05
"""Rejected over accepted steps on the benchmark's 1000 orbits at rtol 1e-10. With the kink in the right-hand side:
0.71 (14,236 of 20,005); with the steps ended at the roots: 6 of 12,399 (5e-4); the plain rigid body's: 0."""


def _prepared(case, orbits, alpha0=(5.0, 5.0, 5.0), alpha_dot0=(0.0, 0.0, 0.0), samples=21):
    t = np.linspace(0.0, orbits * ORBIT.period_s, samples)
    prep = nonlinear.prepare_run(MOMENTS, ORBIT, np.radians(alpha0), np.asarray(alpha_dot0, dtype=float), t,
                                 "gravity_gradient", 1e-10, nonlinear.MAX_STEPS, **case)
    return prep, t * N


def _integrate(prep, tau, rtol):
    """The compiled loop's states (N, len(y0)) and its (status, samples, nfev, steps, rejected, ...)."""
    y = np.zeros((tau.size, prep.y0.size))
    ext = prep.ext
    out = kernels.integrate(prep.params, prep.y0, tau, rtol, rtol, nonlinear.MAX_STEPS, math.inf, True, y,
                            new_metrics(0.01, tau[-1]), ext.ext, ext.terms, ext.plates)
    return y, out


def _reference(prep, tau):
    """solve_ivp DOP853 at rtol = atol = 1e-13 on rhs_full, the plates' areas switching at each evaluation."""
    ext = prep.ext
    assert np.all(ext.plates[:, kernels.PL_BRANCH] == 0.0)  # the kinked model: no branch held

    def f(s, y):
        dy = np.empty_like(y)
        kernels.rhs_full(s, y, prep.params, ext.ext, ext.terms, ext.plates, dy)
        return dy

    sol = solve_ivp(f, (tau[0], tau[-1]), prep.y0, method="DOP853", rtol=1e-13, atol=1e-13, t_eval=tau)
    assert sol.status == 0
    return sol.y.T


def _difference(y, ref):
    """(largest |q - q_ref| up to sign, with q normalised; largest |w - w_ref| (w / n units))."""
    qa = y[:, :4] / np.linalg.norm(y[:, :4], axis=1)[:, None]
    qb = ref[:, :4] / np.linalg.norm(ref[:, :4], axis=1)[:, None]
    dq = np.minimum(np.abs(qa - qb).max(axis=1), np.abs(qa + qb).max(axis=1))
    return float(dq.max()), float(np.abs(y[:, 4:7] - ref[:, 4:7]).max())


@pytest.mark.parametrize("rtol", sorted(AGREEMENT))
def test_the_benchmark_case_agrees_with_the_kinked_reference(rtol):
    prep, tau = _prepared(BENCHMARK, 5)
    plates_before = prep.ext.plates.copy()
    y, (status, samples, *_) = _integrate(prep, tau, rtol)
    assert status == kernels.STATUS_DONE and samples == tau.size
    assert np.array_equal(prep.ext.plates, plates_before)  # the run held its branches in its own copy
    dq, dw = _difference(y, _reference(prep, tau))
    assert dq < AGREEMENT[rtol] and dw < AGREEMENT[rtol], (
        f"expected the states within {AGREEMENT[rtol]:g} of the reference at rtol {rtol:g}, found {dq:.3g} in q "
        f"and {dw:.3g} in w / n")


def test_steps_over_a_face_turning_edge_on_are_not_rejected():
    t = np.linspace(0.0, 1000 * ORBIT.period_s, 11)
    h = nonlinear.simulate_nonlinear(MOMENTS, ORBIT, np.radians([5.0, 5.0, 5.0]), np.zeros(3), t, rtol=1e-10,
                                     **BENCHMARK)
    assert h.success
    d = h.diagnostics
    ratio = d["rejected_steps"] / d["steps"]
    assert ratio < REJECTED_PER_STEP_MAX, (f"expected fewer than {REJECTED_PER_STEP_MAX} rejected steps per accepted "
                                           f"one, found {ratio:.3f} ({d['rejected_steps']} of {d['steps']})")


def test_one_sided_plates_agree_with_the_reference_without_rejections():
    prep, tau = _prepared(ONE_SIDED, 5)
    y, (status, samples, _, steps, rejected, *_) = _integrate(prep, tau, 1e-10)
    assert status == kernels.STATUS_DONE and samples == tau.size
    ref = _reference(prep, tau)
    # both faces of the pair see the flow in turn: the run crosses the one-sided kinks
    b1 = 2.0 * (ref[:, 1] * ref[:, 2] + ref[:, 0] * ref[:, 3]) / np.sum(ref[:, :4] ** 2, axis=1)
    assert b1.min() < 0.0 < b1.max()
    dq, dw = _difference(y, ref)
    assert dq < AGREEMENT[1e-10] and dw < AGREEMENT[1e-10], (dq, dw)
    assert rejected / steps < REJECTED_PER_STEP_MAX, (rejected, steps)


EDGE_ON_PLATE = (2.0, [1.0, 0.0, 0.0], [0.3, 0.0, 0.2])
"""At zero angles v = A e2 = e2 in body axes exactly: a plate of normal e1 is exactly edge-on to the flow (n.v = 0
to the last bit), with its centre of pressure off the centre of mass so that its drag turns the body once wetted."""


def _edge_on(two_sided, kick):
    """A plate exactly edge-on at t = 0 (EDGE_ON_PLATE, with its opposite face for a pair), set turning by a rate
    about z (kick "+rate" / "-rate": n.v' != 0 at the start) or by a constant body torque about z from rest in
    LVLH (kick "+torque" / "-torque": n.v' = 0 at the start, n.v'' of that sign)."""
    plates = [EDGE_ON_PLATE] + ([(2.0, [-1.0, 0.0, 0.0], EDGE_ON_PLATE[2])] if two_sided else [])
    disturbances = [dist.aerodynamic_torque(density_kg_m3=1e-11, plates=plates)]
    sign = 1.0 if kick[0] == "+" else -1.0
    alpha_dot0 = (0.0, 0.0, 0.0)
    if kick.endswith("rate"):
        alpha_dot0 = (0.0, 0.0, sign * 2e-5)  # rad/s, ~0.02 n
    else:
        disturbances.append(dist.constant_torque([0.0, 0.0, sign * 2e-5], "body"))
    return {"disturbances": disturbances}, alpha_dot0


@pytest.mark.parametrize("rate", [2e-5, -2e-5, 0.0])
def test_an_edge_on_plate_starts_on_the_side_its_rate_turns_it_to(rate):
    """n.v = 0 exactly: the branch is the sign of d(n.v)/dtau = n.(v x w_r), +1 where that is 0 too."""
    case, alpha_dot0 = _edge_on(False, "+rate")
    prep, _ = _prepared(case, 1, alpha0=(0.0, 0.0, 0.0), alpha_dot0=(0.0, 0.0, rate))
    y, plates = prep.y0, prep.ext.plates.copy()
    g = np.empty(1)
    switching.switch_values(0.0, y, prep.ext.ext, plates, 0, g)
    assert g[0] == 0.0
    switching.hold_branches(y, prep.ext.ext, plates, 0, g)
    # the side the reference's n.v is on a little later (+1 where it stays edge-on)
    later = _reference(prep, np.array([0.0, 1e-3]))[-1]
    switching.switch_values(1e-3, later, prep.ext.ext, plates, 0, g)
    assert (g[0] == 0.0) == (rate == 0.0)
    assert plates[0, kernels.PL_BRANCH] == (-1.0 if g[0] < 0.0 else 1.0)


EDGE_ON_AGREEMENT = 2e-10
"""Largest difference from the reference (q up to sign, and w / n) over the 2 orbits from edge-on at rtol 1e-12:
measured 1.5e-12 to 2.2e-11 in q and 6e-12 to 5.4e-11 in w / n over the eight cases; a margin of 4. A branch
held wrong from the start to the step's first probe (not turned and the step redone) makes the pair from rest
(-torque) differ by 5.6e-10 and 1.0e-9; a first branch of +1 for every edge-on plate whatever its rate (and
no redo), the pair turned by a rate by 3e-6."""


@pytest.mark.parametrize("two_sided", [False, True], ids=["one-sided", "pair"])
@pytest.mark.parametrize("kick", ["+rate", "-rate", "+torque", "-torque"])
def test_a_plate_exactly_edge_on_at_the_start_agrees_with_the_reference(two_sided, kick):
    """Over 2 orbits at rtol 1e-12, within EDGE_ON_AGREEMENT of the reference. From rest in LVLH the side the plate
    leaves to is known only once it has left (n.v' = 0): a wrong first branch is turned and the first step
    redone."""
    case, alpha_dot0 = _edge_on(two_sided, kick)
    prep, tau = _prepared(case, 2, alpha0=(0.0, 0.0, 0.0), alpha_dot0=alpha_dot0)
    y, (status, samples, *_) = _integrate(prep, tau, 1e-12)
    assert status == kernels.STATUS_DONE and samples == tau.size
    dq, dw = _difference(y, _reference(prep, tau))
    assert dq < EDGE_ON_AGREEMENT and dw < EDGE_ON_AGREEMENT, (dq, dw)


CUBESAT = np.array([0.035, 0.034, 0.0072])  # kg m^2, a 3U CubeSat (benchmarks/per_step.py --magnetics)
CUBESAT_ORBIT = circular_orbit(altitude_m=600e3)
CONVERGED = 1e-6
"""rtol 1e-10 against 1e-14 over one orbit of the tumbling CubeSat with rods and a box, largest difference in q, w / n
and the rods' states: measured 6e-9, 7.6e-8 and 2.6e-9 (the tumble amplifies the integration error: 1e-11 gives
2.3e-7). With the kinks in the right-hand side the run at 1e-10 differs by 1.6e-3 (a face turning edge-on);
a plate's root missed where it lies after a rod's root in the same step, by 1.5e-4."""


def test_plates_and_hysteresis_rods_switch_in_one_run():
    field = magnetic_field("tilted_dipole", inclination_rad=math.radians(55.0), raan_rad=0.4, arg_latitude0_rad=0.3)
    rods = [hysteresis_rod(axis, 7.5e-8, 12.0, 0.004, 0.027) for axis in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])]
    box = dist.aerodynamic_torque(density_kg_m3=1e-11, projected_areas_m2=[0.03, 0.03, 0.01],
                                  cp_offset_m=[0.01, 0.0, 0.02])
    t = np.linspace(0.0, CUBESAT_ORBIT.period_s, 21)
    prep = nonlinear.prepare_run(CUBESAT, CUBESAT_ORBIT, np.radians([10.0, 5.0, 20.0]), np.array([1e-3, 0.0, 0.0]),
                                 t, "gravity_gradient", 1e-10, nonlinear.MAX_STEPS, disturbances=[box],
                                 magnetics=magnetics(field, [0.0, 0.0, 0.05], rods))
    tau = t * CUBESAT_ORBIT.mean_motion_rad_s
    assert prep.ext.plates.shape[0] == 3 and prep.y0.size == 9  # the box's three plates, two rod states
    coarse, (status, samples, *_) = _integrate(prep, tau, 1e-10)
    fine, _ = _integrate(prep, tau, 1e-14)
    assert status == kernels.STATUS_DONE and samples == tau.size
    dq, dw = _difference(coarse, fine)
    dx = float(np.abs(coarse[:, 7:] - fine[:, 7:]).max())
    assert max(dq, dw, dx) < CONVERGED, (dq, dw, dx)


def test_a_held_side_is_the_kinked_area_on_that_side_in_both_right_hand_sides():
    """rhs_disturbed (the loop's) and rhs_full (the generic extensions) take the held side alike; held on the side
    n.v is on, the area is |n.v| or max(0, n.v) to the bit, and only a side against n.v marks the plate seen."""
    prep, _ = _prepared({"damper": rate_damper([0.003, 0.003, 0.003]),
                         "disturbances": [BOX, DIPOLE] + ONE_SIDED["disturbances"][1:]}, 1)
    ext, terms = prep.ext.ext, prep.ext.terms
    rng = np.random.default_rng(29)
    for _ in range(20):
        y = np.concatenate([rng.normal(size=4), rng.normal(size=3)])
        plates = prep.ext.plates.copy()
        g = np.empty(plates.shape[0])
        switching.switch_values(0.3, y, ext, plates, 0, g)
        kinked = np.empty(7)
        kernels.rhs_full(0.3, y, prep.params, ext, terms, plates, kinked)
        plates[:, kernels.PL_BRANCH] = np.where(g < 0.0, -1.0, 1.0)
        for rhs in (kernels.rhs_full, kernels.rhs_disturbed):
            held = np.empty(7)
            rhs(0.3, y, prep.params, ext, terms, plates, held)
            assert held.tobytes() == kinked.tobytes()
            assert np.all(plates[:, kernels.PL_SEEN] == 0.0)
        plates[0, kernels.PL_BRANCH] *= -1.0  # against its n.v: another area, and seen
        other = {}
        for rhs in (kernels.rhs_full, kernels.rhs_disturbed):
            plates[:, kernels.PL_SEEN] = 0.0
            other[rhs] = np.empty(7)
            rhs(0.3, y, prep.params, ext, terms, plates, other[rhs])
            assert plates[0, kernels.PL_SEEN] == 1.0 and np.all(plates[1:, kernels.PL_SEEN] == 0.0)
        assert other[kernels.rhs_full].tobytes() == other[kernels.rhs_disturbed].tobytes()
        assert not np.array_equal(other[kernels.rhs_full], kinked)
