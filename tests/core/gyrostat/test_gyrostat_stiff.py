"""Stiff dampers: core.gyrostat.stiff's split against an exact reference (tests/core/exact_eigen.py).

The reference builds each block's state matrix from the physics in exact rational arithmetic and
finds its roots by Newton's method in 100-digit decimals: no floating-point eigensolver, so its real
parts are the model's however stiff the damper. The design of the issue: [100, 200, 250] kg m^2 at
500 km (Lagrange region), a sphere of Jd = 5 kg m^2 or a rate damper, c from 1e-3 to 1e12 N m s.
"""

import numpy as np
import pytest

from core.gyrostat.damper_tuning import rate_damper_design, spherical_damper_design, tune_damper
from core.gyrostat.model import (
    RateDamper,
    SphericalDamper,
    block_states,
    gyrostat_linear_model,
    gyrostat_state_matrix,
)
from core.gyrostat.stiff import STIFF_RATIO, StiffDamperError, energy_forms
from core.orbit import circular_orbit
from tests.core.exact_eigen import reference_eigenvalues

N = circular_orbit(altitude_m=500e3).mean_motion_rad_s
BODY = [100.0, 200.0, 250.0]
JD = 5.0
COEFFICIENTS = [1e-3, 1e-1, 1.0, 10.0, 1e2, 1e3, 1e4, 1e5, 1e6, 1e8, 1e10, 1e12]

SPLIT_FLOOR = 1e-12
"""The split's real parts against the exact reference: within their stated relative accuracy, or within
1e-12 relative (the reference's own start-up: its matrix entries are the float inputs exactly, while
core rounds c / Jd and friends once each; those relative 1e-16 changes of the physics move a real part by
about as much relative, far below 1e-12)."""
PLAIN_RTOL = 1e-6
"""Below STIFF_RATIO numpy's eig of the whole matrix answers: its slowest decay rate must be within
1e-6 of the exact one there (measured: 5e-7 at the threshold for the sphere, 2e-10 for the rate damper)."""


def _damper(kind, c, jd=JD):
    return SphericalDamper(jd, c) if kind == "spherical" else RateDamper((c, c, c))


def _reference(model, kind, c, hz=0.0, jd=JD):
    """{block: [(eigenvalue ours, (re, im) exact)]} for every eigenvalue of the model."""
    ry, pitch = block_states(model.damper)
    if model.block_eigenvalues is not None:
        ours = {"roll_yaw": model.block_eigenvalues[0], "pitch": model.block_eigenvalues[1]}
    else:
        a = model.state_matrix
        ours = {"roll_yaw": np.linalg.eigvals(a[np.ix_(ry, ry)]), "pitch": np.linalg.eigvals(a[np.ix_(pitch, pitch)])}
    ref = reference_eigenvalues(model.moments_kg_m2, N, ours, hz, sphere=(jd, c) if kind == "spherical" else None,
                                rate=(c, c, c) if kind == "rate" else None)
    return {k: list(zip(ours[k], ref[k], strict=True)) for k in ours}


@pytest.mark.parametrize("kind", ["spherical", "rate"])
@pytest.mark.parametrize("c", COEFFICIENTS)
def test_the_lagrange_design_is_asymptotically_stable_at_every_coefficient(kind, c):
    """The issue's table: c = 1e5 gave asymptotically_stable false, c >= 1e6 unstable (sphere), c >= 1e9
    neutral (rate damper). Every mode of the Lagrange design decays, and the slowest decay rate is the exact
    model's (to the stated accuracy on the split path, to PLAIN_RTOL on eig's)."""
    model = gyrostat_linear_model(BODY, N, None, _damper(kind, c))
    assert model.verdict == "stable"
    assert model.asymptotically_stable
    assert model.slowest_decay_rate_1_s > 0.0
    exact = min(-float(re) for pairs in _reference(model, kind, c).values() for _, (re, _im) in pairs)
    if model.conditioning is None:
        assert model.slowest_decay_rate_1_s == pytest.approx(exact, rel=PLAIN_RTOL)
    else:
        rel = max(model.conditioning.slowest_decay_relative_accuracy, SPLIT_FLOOR)
        assert model.slowest_decay_rate_1_s == pytest.approx(exact, rel=rel)
        assert model.conditioning.decay_threshold_1_s < model.slowest_decay_rate_1_s


@pytest.mark.parametrize("kind", ["spherical", "rate"])
def test_every_eigenvalue_of_a_stiff_damper_is_the_exact_models(kind):
    c = 1e12
    model = gyrostat_linear_model(BODY, N, None, _damper(kind, c))
    assert model.conditioning is not None
    for pairs in _reference(model, kind, c).values():
        for ours, (re, im) in pairs:
            assert ours.imag == pytest.approx(float(im), rel=SPLIT_FLOOR, abs=SPLIT_FLOOR * N)
            assert ours.real == pytest.approx(float(re), rel=max(model.conditioning.slowest_decay_relative_accuracy,
                                                                  SPLIT_FLOOR))


def test_the_slow_decay_follows_its_asymptotic_laws():
    """Sphere locked to the body: the slow decay goes as 1 / c; rate damper pinning the rate: the attitude
    creeps back at K / D, so the slowest root is -min_i K_i / D (K_i the static stiffness, N m / rad)."""
    products = [gyrostat_linear_model(BODY, N, None, SphericalDamper(JD, c)).slowest_decay_rate_1_s * c
                for c in (1e6, 1e9, 1e12)]
    np.testing.assert_allclose(products, products[0], rtol=1e-9)
    p, _ = energy_forms(BODY, N, 0.0, None)
    creep = min(p[i, i] for i in range(3))
    for d in (1e9, 1e12):
        model = gyrostat_linear_model(BODY, N, None, RateDamper((d, d, d)))
        assert model.slowest_decay_rate_1_s == pytest.approx(creep / d, rel=1e-6)  # O(K I / D^2) corrections
        fastest = max(m.decay_rate_1_s for m in model.modes)
        assert fastest == pytest.approx(d / BODY[0], rel=1e-9)  # the fast pole -D / I


def test_fast_sphere_poles_are_c_over_the_reduced_inertia():
    c = 1e10
    model = gyrostat_linear_model(BODY, N, None, SphericalDamper(JD, c))
    fast = sorted(m.decay_rate_1_s for m in model.modes)[-3:]
    expected = sorted(c / JD + c / i for i in BODY)
    np.testing.assert_allclose(fast, expected, rtol=1e-9)  # s' = -(c/Jd + c/I) s + O(n) terms


@pytest.mark.parametrize("seed", range(6))
def test_random_stiff_designs_match_the_exact_model_or_are_refused(seed):
    """Any design (Lagrange, DeBra-Delp, unstable), any wheel: the split's eigenvalues are the exact model's
    to their stated accuracy, and the verdict is the exact model's; or the design is refused with the reason."""
    rng = np.random.default_rng(seed)
    for _ in range(6):
        while True:
            m = rng.uniform(50.0, 300.0, 3)
            if 2 * m.max() < m.sum():
                break
        order = int(rng.integers(0, 3))  # Lagrange (Iz > Iy > Ix), DeBra-Delp (Iy > Ix > Iz), or as drawn
        m = np.sort(m)[[0, 1, 2]] if order == 0 else (np.sort(m)[[1, 2, 0]] if order == 1 else m)
        hz = float(rng.choice([0.0, rng.normal(0.0, 0.2)]))
        kind = str(rng.choice(["spherical", "rate"]))
        c = float(10.0 ** rng.uniform(3.0, 12.0))
        jd = float(rng.uniform(0.5, 20.0))
        try:
            model = gyrostat_linear_model(m, N, [0.0, 0.0, hz], _damper(kind, c, jd))
        except StiffDamperError as e:
            assert "cannot be told" in str(e)
            continue
        if model.conditioning is None:
            continue
        worst = []
        for pairs in _reference(model, kind, c, hz, jd).values():
            for ours, (re, _im) in pairs:
                worst.append((float(re), ours.real))
        rel = max(model.conditioning.slowest_decay_relative_accuracy, SPLIT_FLOOR)
        exact_max = max(re for re, _ in worst)
        exact_verdict = "unstable" if exact_max > 0 else "stable"
        assert model.verdict == exact_verdict, (m, hz, kind, c, jd)
        slowest = min(worst, key=lambda p: -p[0])
        assert slowest[1] == pytest.approx(slowest[0], rel=rel), (m, hz, kind, c, jd)


def test_the_energy_balance_holds_for_the_state_matrix():
    """P A + A^T P = -2 Q: the identity the split's real parts rest on, for wheel and either damper."""
    for damper, hz in ((SphericalDamper(JD, 0.3), 0.0), (SphericalDamper(JD, 0.3), 0.7),
                       (RateDamper((0.1, 0.2, 0.3)), -0.2), (None, 0.4)):
        a = gyrostat_state_matrix(BODY, N, [0.0, 0.0, hz], damper)
        p, q = energy_forms(BODY, N, hz, damper)
        scale = np.max(np.abs(p @ a))
        np.testing.assert_allclose(p @ a + a.T @ p + 2.0 * q, 0.0, atol=1e-15 * scale)


def test_below_the_stiffness_ratio_eig_answers_as_before():
    """A damper slower than STIFF_RATIO times the librations keeps numpy's eig (and its bytes)."""
    model = gyrostat_linear_model(BODY, N, None, SphericalDamper(0.5, 0.02))
    assert model.conditioning is None and model.block_eigenvalues is None
    # the sphere's rate c / Jd + c / Ix = 0.21 c (1/s) against STIFF_RATIO times the fastest libration
    fastest = max(abs(m.eigenvalue) for m in gyrostat_linear_model(BODY, N).modes)
    c_threshold = STIFF_RATIO * fastest / (1.0 / JD + 1.0 / BODY[0])
    assert gyrostat_linear_model(BODY, N, None, SphericalDamper(JD, 0.9 * c_threshold)).conditioning is None
    assert gyrostat_linear_model(BODY, N, None, SphericalDamper(JD, 1.1 * c_threshold)).conditioning is not None


@pytest.mark.parametrize("design", [spherical_damper_design(JD), rate_damper_design([1.0, 1.0, 1.0])],
                         ids=["spherical", "rate"])
def test_the_tuning_curve_of_stiff_coefficients_is_smooth(design):
    """[1e11, 1e12] N m s drew noise: now sigma c is the asymptote's constant to rounding, the curve falls
    monotonically, and the optimum is the range's low edge (every mode decays: not 'no optimum')."""
    curve = tune_damper(BODY, N, design, None, (1e11, 1e12), 41)
    sig = curve.slowest_decay_rate_1_s
    assert np.all(sig > 0.0)
    assert np.all(np.diff(sig) < 0.0)
    np.testing.assert_allclose(sig * curve.coefficient_n_m_s, sig[0] * curve.coefficient_n_m_s[0], rtol=1e-9)
    assert curve.optimum is not None and curve.optimum.at_range_edge
    assert curve.optimum.coefficient_n_m_s == pytest.approx(1e11)


@pytest.mark.parametrize("coefficients", [(1e12, 0.0, 0.0), (0.0, 1e9, 0.0), (1e10, 3.0, 0.0), (1e12, 1e12, 0.0)])
def test_a_rate_damper_stiff_on_some_axes_only(coefficients):
    """Only the stiff axes' rates are fast; an axis the damper does not reach stays on the imaginary axis
    exactly (neutral), the others decay as the exact model's."""
    model = gyrostat_linear_model(BODY, N, None, RateDamper(coefficients))
    assert model.conditioning is not None
    ref = reference_eigenvalues(BODY, N, {"roll_yaw": model.block_eigenvalues[0], "pitch": model.block_eigenvalues[1]},
                                rate=coefficients)
    for block, ours in zip(("roll_yaw", "pitch"), model.block_eigenvalues, strict=True):
        for lam, (re, im) in zip(ours, ref[block], strict=True):
            assert lam.real == pytest.approx(float(re), rel=1e-12, abs=1e-16 * N)
            assert lam.imag == pytest.approx(float(im), rel=1e-12, abs=1e-16 * N)
    expected_pitch = "neutral" if coefficients[2] == 0.0 else "stable"
    assert model.block_verdicts == ("stable", expected_pitch)
    assert model.verdict == ("neutral" if coefficients[2] == 0.0 else "stable")
