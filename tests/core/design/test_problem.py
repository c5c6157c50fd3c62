"""core.design.problem and core.design.pointing: the evaluation of a design vector against independent formulas."""

import math

import numpy as np
import pytest

from core.body.mass_models import boom_model, box, mass_properties
from core.design import (
    COL,
    Constraint,
    DesignProblem,
    PointingIndexError,
    PointingSpec,
    evaluate,
    evaluate_rows,
)
from core.disturbances import models as dist
from core.errors import InputError
from core.gyrostat.damper_tuning import rate_damper_design
from core.gyrostat.linear import gyrostat_linear_model
from core.orbit import circular_orbit

ORBIT = circular_orbit(altitude_m=500e3)
BUS = box(100.0, (0.5, 1.5, 1.0), name="bus")
TORQUE_N_M = 1e-6
RTOL = 1e-9
"""The evaluation and the formulas below compute the same quantities by different float paths (a linear solve
against a division): they agree to rounding, far inside 1e-9."""


def boom_problem(**kw):
    args = dict(fixed_parts=(BUS,), boom_axis="x", boom_root_m=0.25, boom_mass_per_length_kg_m=0.2, orbit=ORBIT,
                variables=("boom_length_m", "tip_mass_kg"), low=(0.0, 0.0), high=(10.0, 10.0),
                objectives=("added_mass_kg", "pointing_rad"),
                disturbances=(dist.constant_torque([0.0, 0.0, TORQUE_N_M], frame="body", name="pitch"),))
    args.update(kw)
    return DesignProblem(**args)


def test_a_boom_design_gives_the_pitch_offset_of_its_static_stiffness():
    p = boom_problem()
    e = evaluate(p, [4.0, 1.5])
    mp = mass_properties(boom_model(100.0, (0.5, 1.5, 1.0), 4.0, 0.2, 1.5, "x"))
    ix, iy, _ = np.diag(mp.inertia_tensor_kg_m2)
    n = ORBIT.mean_motion_rad_s
    # pitch: Iz az'' + 3 n^2 (Iy - Ix) az = Mz, so a constant Mz holds az = Mz / (3 n^2 (Iy - Ix))
    assert e.quantity("pointing_rad") == pytest.approx(TORQUE_N_M / (3 * n * n * (iy - ix)), rel=RTOL)
    assert e.quantity("added_mass_kg") == pytest.approx(0.2 * 4.0 + 1.5, rel=1e-15)
    assert e.quantity("total_mass_kg") == pytest.approx(101.0 + 1.3, rel=1e-15)
    assert e.verdict == "stable" and e.region_id == 1 and e.feasible and e.reason is None
    assert e.quantity("settling_time_s") == math.inf  # no damper: nothing decays


def test_the_bus_alone_is_infeasible_and_says_why():
    e = evaluate(boom_problem(constraints=(Constraint("pointing_rad", "max", 1e-3),)), [0.0, 0.0])
    assert not e.feasible and e.quantity("violation") > 0
    assert e.verdict == "unstable" and "the linear verdict is unstable" in e.reason
    assert "pointing budget is unbounded" in e.reason


def test_a_constraint_adds_its_relative_excess():
    ok = evaluate(boom_problem(), [4.0, 1.5])
    bound = ok.quantity("pointing_rad") / 2
    e = evaluate(boom_problem(constraints=(Constraint("pointing_rad", "max", bound),)), [4.0, 1.5])
    assert e.quantity("violation") == pytest.approx(1.0, rel=1e-12)  # twice the bound: 100 % over
    assert "pointing_rad" in e.reason and "above its max" in e.reason


def test_a_damped_design_settles_as_the_gyrostat_model_says():
    p = boom_problem(variables=("boom_length_m", "tip_mass_kg", "damper_coefficient_n_m_s"), low=(0, 0, 0),
                     high=(10, 10, 1), damper=rate_damper_design([1.0, 1.0, 1.0]), damper_mass_kg=0.5,
                     damper_mass_per_coefficient_kg_per_n_m_s=2.0, objectives=("settling_time_s",))
    e = evaluate(p, [4.0, 1.5, 0.05])
    gm = gyrostat_linear_model(e.row[COL["inertia_x_kg_m2"]:COL["inertia_z_kg_m2"] + 1], ORBIT.mean_motion_rad_s,
                               None, e.damper)
    assert e.quantity("settling_time_s") == gm.settling_time_s
    assert e.quantity("added_mass_kg") == pytest.approx(0.8 + 1.5 + 0.5 + 2.0 * 0.05, rel=1e-15)


def test_rows_do_not_depend_on_how_the_vectors_are_split():
    p = boom_problem()
    xs = np.random.default_rng(3).uniform(0, 10, (12, 2))
    whole, _ = evaluate_rows(p, xs)
    parts = np.vstack([evaluate_rows(p, xs[i:i + 5])[0] for i in range(0, 12, 5)])
    assert whole.tobytes() == parts.tobytes()


@pytest.mark.parametrize(("kw", "message"), [
    (dict(variables=(), low=(), high=()), "expected at least one of"),
    (dict(variables=("boom_length_m",), low=(2.0,), high=(1.0,)), "expected finite low <= high"),
    (dict(variables=("tip_mass_kg",), low=(-1.0,), high=(1.0,)), "expected low >= 0"),
    (dict(objectives=("pointing_rad", "pointing_rad")), "expected distinct names"),
    (dict(objectives=("settling_time_s",)), "settling_time_s needs a damper"),
    (dict(variables=("damper_coefficient_n_m_s",), low=(0.0,), high=(1.0,)), "needs a damper kind"),
])
def test_a_problem_no_evaluation_could_answer_is_refused(kw, message):
    with pytest.raises(InputError, match=message):
        boom_problem(**kw)


@pytest.mark.parametrize(("kw", "message"), [
    (dict(index="rpe"), "rpe needs a probability"),
    (dict(index="xpe"), "expected one of ape, mpe, rpe, pde"),
    (dict(window_s=10.0), "pointing.window_s: expected a probability with it"),
    (dict(interpretation="temporal"), "pointing.interpretation: expected a probability with it"),
    (dict(index="rpe", probability=0.95), "rpe needs window_s"),
    (dict(probability=1.5), "probability must lie strictly between 0 and 1"),
    (dict(probability=0.9, interpretation="sometimes"), "expected one of mixed, temporal, ensemble"),
    (dict(line_of_sight=(0.0, 0.0, 0.0)), "non-zero vector"),
])
def test_pointing_neither_the_peak_nor_the_statistics_can_answer_is_refused(kw, message):
    with pytest.raises(InputError, match=message):
        PointingSpec(**kw)
    if "index" in kw:
        with pytest.raises(PointingIndexError):
            PointingSpec(**kw)


STATISTICS_RTOL = 1e-12
"""The same engine on the same plant and sources (core.pointing.statistics.ecss_budget): the same numbers."""


@pytest.mark.parametrize("kw", [dict(probability=0.95), dict(index="rpe", window_s=600.0, probability=0.99),
                                dict(probability=0.9, line_of_sight=(1.0, 0.0, 1.0))])
def test_with_a_probability_pointing_is_the_statistics_engines_bound(kw):
    from core.pointing.statistics import ecss_budget

    spec = PointingSpec(**kw)
    p = boom_problem(disturbances=(dist.constant_torque([0.0, 0.0, TORQUE_N_M], frame="body", name="pitch"),
                                   dist.harmonic_torque(1, [1e-7, 0.0, 0.0], [0.0, 0.0, 3e-7], frame="lvlh")),
                     pointing=spec)
    e = evaluate(p, [4.0, 1.5])
    moments = e.row[COL["inertia_x_kg_m2"]:COL["inertia_z_kg_m2"] + 1]
    _, stats = ecss_budget(moments, ORBIT, p.disturbances, spec.statistics())
    index = stats.indices[0]
    expected = index.line_of_sight_rad if spec.line_of_sight is not None else max(index.total_rad)
    assert e.quantity("pointing_rad") == pytest.approx(expected, rel=STATISTICS_RTOL)
    steady = evaluate(boom_problem(disturbances=p.disturbances), [4.0, 1.5]).quantity("pointing_rad")
    assert e.quantity("pointing_rad") != steady  # the bound at a probability is not the peak


def test_a_line_of_sight_along_the_pitch_axis_sees_no_pitch_error():
    along = evaluate(boom_problem(pointing=PointingSpec(line_of_sight=(0.0, 0.0, 2.0))), [4.0, 1.5])
    across = evaluate(boom_problem(pointing=PointingSpec(line_of_sight=(1.0, 0.0, 0.0))), [4.0, 1.5])
    largest = evaluate(boom_problem(), [4.0, 1.5])
    assert along.quantity("pointing_rad") == 0.0  # a turn about z leaves the z axis where it is
    assert across.quantity("pointing_rad") == pytest.approx(largest.quantity("pointing_rad"), rel=1e-12)


@pytest.mark.parametrize("plant", ["rigid", "rate damper and wheel", "sphere"])
def test_the_steady_total_is_the_budgets_total_to_the_bit(plant):
    from core.design.pointing import steady_total
    from core.gyrostat.inputs import RateDamper, SphericalDamper
    from core.pointing.budget import pointing_budget

    moments = np.array([27.1, 268.3, 270.9])
    wheel, damper = {"rigid": (None, None), "rate damper and wheel": ((0.0, 0.0, 0.02), RateDamper((0.05, 0.02, 0.05))),
                     "sphere": (None, SphericalDamper(2.0, 0.01))}[plant]
    sources = (dist.constant_torque([2e-7, -1e-7, 1e-6], frame="body", name="leak"),
               dist.harmonic_torque(1, [1e-7, 0.0, 0.0], [0.0, 3e-8, 2e-7], frame="lvlh"),
               dist.harmonic_torque(2, [0.0, 1e-7, 0.0], [5e-8, 0.0, 0.0], frame="body"))
    total = steady_total(moments, ORBIT, sources, wheel, damper)
    budget = pointing_budget(moments, ORBIT, sources, wheel_momentum_n_m_s=wheel, damper=damper).total
    assert total.bounded and budget.bounded
    assert total.peak_rad.tobytes() == np.asarray(budget.peak_rad, dtype=float).tobytes()
    static = steady_total(moments, ORBIT, sources[:1], wheel, damper).peak_rad
    assert static.tobytes() == np.asarray(pointing_budget(moments, ORBIT, sources[:1], wheel_momentum_n_m_s=wheel,
                                                          damper=damper).total.peak_rad).tobytes()


def test_an_unbounded_total_names_its_source():
    from core.design.pointing import steady_total

    total = steady_total(np.array([100.0, 100.0, 200.0]), ORBIT, boom_problem().disturbances)  # Iy = Ix: no pitch
    assert not total.bounded and total.reason.startswith("pitch: ")


MARGIN_ATOL = 1e-14
"""The same functions on arrays as on scalars: elementwise the same arithmetic, to rounding of the curve search."""


def test_the_margins_of_many_designs_are_those_of_each():
    from core.design import stability_margins

    p = boom_problem(objectives=("stability_margin",))
    xs = np.random.default_rng(5).uniform(0, 10, (30, 2))
    rows = np.array([evaluate(p, x).row for x in xs])
    many = stability_margins(rows[:, COL["inertia_x_kg_m2"]:COL["inertia_z_kg_m2"] + 1])
    assert np.any(many > 0) and np.any(many < 0)
    np.testing.assert_allclose(many, rows[:, COL["stability_margin"]], rtol=0, atol=MARGIN_ATOL)
