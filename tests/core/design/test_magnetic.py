"""core.design with hysteresis rods: the settling time by the nonlinear simulation, the rods' and magnet's mass,
the magnet in the budget, integrator trouble as data.

The simple case: a boom satellite in a polar orbit of the aligned dipole, two rods in the orbit plane (body x
and y) and a pure pitch libration. The field lies in the orbit plane, so the rods' torque is along the orbit
normal and the motion stays planar: a one-axis libration damped by the rods' hysteresis, which settles sooner
the more rod volume it has (over the range below; much bigger rods force a libration of their own).
"""

import math

import numpy as np
import pytest

from core.body.mass_models import box
from core.design import COL, Constraint, DesignProblem, SettlingSpec, evaluate, evaluate_rows
from core.disturbances import models as dist
from core.errors import InputError
from core.magnetics import hysteresis_rod, magnetic_field, magnetics, settling
from core.orbit import circular_orbit
from core.simulation.nonlinear import simulate_nonlinear

ORBIT = circular_orbit(altitude_m=500e3)
BUS = box(10.0, (0.2, 0.6, 0.2), name="bus")
FIELD = magnetic_field("aligned_dipole", inclination_rad=math.radians(90.0))
ROD = dict(coercivity_a_m=12.0, remanence_t=0.004, saturation_t=0.027)
RODS = (hysteresis_rod([1.0, 0.0, 0.0], 1e-5, **ROD), hysteresis_rod([0.0, 1.0, 0.0], 1e-5, **ROD))
SETTLING = SettlingSpec(alpha0_rad=(0.0, 0.0, math.radians(20.0)), threshold_rad=math.radians(10.0),
                        horizon_orbits=100.0, samples_per_orbit=10, rtol=1e-10)
HYMU80_KG_M3 = 8700.0


def rod_problem(**kw):
    args = dict(fixed_parts=(BUS,), boom_axis="x", boom_root_m=0.1, boom_mass_per_length_kg_m=0.05, orbit=ORBIT,
                variables=("rod_volume_m3",), low=(0.0,), high=(3e-5,), objectives=("added_mass_kg", "settling_time_s"),
                fixed={"boom_length_m": 2.0, "tip_mass_kg": 1.0}, magnetics=magnetics(FIELD, (0.0, 0.0, 0.0), RODS),
                rod_density_kg_m3=HYMU80_KG_M3, settling=SETTLING)
    args.update(kw)
    return DesignProblem(**args)


def test_the_settling_time_is_the_nonlinear_runs_settling_against_lvlh():
    p = rod_problem()
    e = evaluate(p, [1e-5])
    m = np.asarray(e.mass_properties.principal.moments_kg_m2)
    rods = tuple(hysteresis_rod(r.axis, 1e-5, **ROD) for r in RODS)
    t = np.linspace(0.0, 100.0 * ORBIT.period_s, 1001)
    h = simulate_nonlinear(m, ORBIT, [0.0, 0.0, math.radians(20.0)], [0.0, 0.0, 0.0], t, rtol=1e-10,
                           magnetics=magnetics(FIELD, (0.0, 0.0, 0.0), rods))
    s = settling(h, math.radians(10.0), "lvlh")
    assert s.settled
    assert e.quantity("settling_time_s") == s.settling_time_s  # the same run: the same float
    assert e.feasible and e.verdict == "stable"


def test_more_rod_volume_settles_sooner_on_a_planar_libration():
    volumes = [6e-6, 1e-5, 1.5e-5, 2e-5]
    rows, errors = evaluate_rows(rod_problem(), np.array(volumes)[:, None])
    times = rows[:, COL["settling_time_s"]]
    assert not errors and np.all(np.isfinite(times))
    assert np.all(np.diff(times) < 0), times


def test_without_rod_volume_it_never_settles_and_a_settling_constraint_fails():
    p = rod_problem(constraints=(Constraint("settling_time_s", "max", 50.0 * ORBIT.period_s),))
    e = evaluate(p, [0.0])  # the undamped libration keeps its 20 deg
    assert e.quantity("settling_time_s") == math.inf
    assert not e.feasible and "settling_time_s inf is above its max" in e.reason


def test_the_rods_and_the_magnet_count_in_the_added_mass():
    p = rod_problem(objectives=("added_mass_kg",), magnet_mass_kg=0.05)
    boom_and_tip = 0.05 * 2.0 + 1.0
    e = evaluate(p, [2e-5])
    assert e.quantity("added_mass_kg") == pytest.approx(boom_and_tip + 0.05 + HYMU80_KG_M3 * 2 * 2e-5, rel=1e-15)
    assert math.isnan(e.quantity("settling_time_s"))  # not asked for: not simulated
    fixed = rod_problem(objectives=("added_mass_kg",), variables=("tip_mass_kg",), low=(0.0,), high=(2.0,))
    e = evaluate(fixed, [1.0])  # the rods keep their own volumes, 1e-5 m^3 each
    assert e.quantity("added_mass_kg") == pytest.approx(boom_and_tip + HYMU80_KG_M3 * 2e-5, rel=1e-15)


def test_the_magnet_enters_the_budget_as_its_dipole_torque():
    magnet = (0.0, 0.0, 0.5)
    torque = dist.magnetic_dipole_torque(magnet, inclination_rad=math.radians(90.0), name="magnet")
    p = rod_problem(objectives=("pointing_rad",), magnetics=magnetics(FIELD, magnet, RODS), magnet_torque=torque)
    given = rod_problem(objectives=("pointing_rad",), disturbances=(torque,))
    assert evaluate(p, [1e-5]).quantity("pointing_rad") == evaluate(given, [1e-5]).quantity("pointing_rad") > 0
    assert evaluate(rod_problem(objectives=("pointing_rad",)), [1e-5]).quantity("pointing_rad") == 0.0


def test_integrator_trouble_is_the_evaluations_reason():
    p = rod_problem(settling=SettlingSpec(alpha0_rad=(0.0, 0.0, 0.35), horizon_orbits=100.0, max_steps=50))
    rows, errors = evaluate_rows(p, np.array([[1e-5]]))
    assert rows[0, COL["feasible"]] == 0.0 and math.isnan(rows[0, COL["settling_time_s"]])
    assert len(errors) == 1 and errors[0][1].startswith("the settling simulation stopped: max_steps = 50")


def test_rod_volume_needs_rods_and_settling_needs_damping():
    with pytest.raises(InputError, match="variables.rod_volume_m3 needs hysteresis rods: give magnetics with at "
                                         "least one rod, found no magnetics"):
        rod_problem(magnetics=None, objectives=("added_mass_kg",))
    with pytest.raises(InputError, match="settling_time_s needs a damper or magnetics"):
        rod_problem(magnetics=None, variables=("tip_mass_kg",), low=(0.0,), high=(1.0,))
    with pytest.raises(InputError, match="settling threshold: expected an angle in"):
        SettlingSpec(threshold_rad=0.0)
