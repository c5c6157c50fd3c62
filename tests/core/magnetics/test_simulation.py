"""A magnet and hysteresis rods in the compiled simulator (core.simulation.nonlinear with magnetics=).

References: an independent right-hand side written here in numpy (the quaternion of A_B/LVLH, Euler's
equations with the GG torque, m x B with B = A B_LVLH from core.disturbances.models.dipole_field_lvlh, and the
Flatley-Henretty rods with dH/dt from the field's rate seen in body axes) integrated by scipy's solve_ivp;
the run without magnetics, bit for bit; the analytic limiting loop.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from core.attitude.frames import a_123, dcm_from_quaternion, omega_from_euler_rates, quaternion_from_dcm
from core.disturbances import models as dist
from core.errors import InputError
from core.integrators import kernels
from core.integrators.magnetics_rhs import MU0_H_M
from core.magnetics import hysteresis_rod, limiting_loop, magnetic_field, magnetics
from core.orbit import circular_orbit, eccentric_orbit
from core.simulation import nonlinear
from core.simulation.nonlinear import simulate_nonlinear

ORBIT = circular_orbit(altitude_m=600e3)
N = ORBIT.mean_motion_rad_s
CUBESAT = np.array([0.035, 0.034, 0.0072])  # kg m^2, a 3U stood on its long (z) axis
ALPHA0 = np.radians([20.0, -10.0, 30.0])
RATES0 = np.array([0.01, -0.005, 0.008])  # rad/s
DIPOLE = magnetic_field("tilted_dipole", inclination_rad=np.radians(55.0), raan_rad=0.4, arg_latitude0_rad=0.3)
IGRF = magnetic_field("igrf", inclination_rad=np.radians(55.0), raan_rad=0.4, epoch="2012-09-13T00:00")
ROD_X = hysteresis_rod([1.0, 0.0, 0.0], 7.5e-8, 12.0, 0.004, 0.027)
ROD_Y = hysteresis_rod([0.0, 1.0, 0.0], 7.5e-8, 12.0, 0.004, 0.027)
REFERENCE_RAD = 1e-7
"""Attitude of the compiled run against solve_ivp DOP853, both at rtol 1e-13, over one orbit of a magnet-dominated
libration (~15 oscillations). Each rod reversal is a kink in dB/dt's rate that costs an adaptive integrator
accuracy (at rtol 1e-12 the rods' B is ~1e-10 T off, at 1e-13 ~1e-13 T), and the libration amplifies what is left;
1e-7 rad leaves room and fails for any wrong term (the rods' torque alone moves the attitude by ~1e-3 rad)."""
ROD_B_T = 1e-9
"""The rods' B of the two integrations at rtol 1e-13 (4e-9 of Bs): they drift apart by ~1e-12 T per reversal,
~1.5e-10 T after the orbit's ~60 reversals of the two rods."""
REFERENCE_RTOL = 1e-13


def _field_and_rate(model, t):
    """B_LVLH (T) and dB_LVLH/dt (T/s) of the dipole by central differences of its closed form (h = 1e-2 s)."""
    def b(tt):
        return dist.dipole_field_lvlh(ORBIT.semi_major_axis_m, model.inclination_rad, model.raan_rad,
                                      model.arg_latitude0_rad + N * tt, model.field_t, model.tilt_rad,
                                      model.axis_longitude_rad)
    h = 1e-2
    return b(t), (b(t + h) - b(t - h)) / (2 * h)


def _reference(model, moments, magnet, rods, t):
    """solve_ivp of [q (A_B/LVLH), omega (rad/s, body), B_rod (T)...] written apart from the kernel."""
    inertia = np.asarray(moments)

    def slope(r, h, rising, b):
        hl = np.tan(np.pi * b / (2 * r.saturation_t)) / r.k_m_a + (-1 if rising else 1) * r.coercivity_a_m
        return ((h - hl) / (2 * r.coercivity_a_m)) ** 2 * 2 * r.k_m_a * r.saturation_t / np.pi * np.cos(
            np.pi * b / (2 * r.saturation_t)) ** 2

    def rhs(tt, y):
        q = y[:4] / np.linalg.norm(y[:4])
        w = y[4:7]
        a = dcm_from_quaternion(q)
        c, o = a[:, 0], a[:, 2]
        bl, dbl = _field_and_rate(model, tt)
        bb = a @ bl
        w_rel = w - N * o
        dbb = a @ dbl - np.cross(w_rel, bb)
        m = np.array(magnet, dtype=float)
        dy = np.empty_like(y)
        for j, r in enumerate(rods):
            h, dh = bb @ r.axis / MU0_H_M, dbb @ r.axis / MU0_H_M
            dy[7 + j] = slope(r, h, dh >= 0, y[7 + j]) * dh
            m = m + y[7 + j] * r.volume_m3 / MU0_H_M * r.axis
        torque = 3 * N**2 * np.cross(c, inertia * c) + np.cross(m, bb)
        dy[4:7] = (torque - np.cross(w, inertia * w)) / inertia
        q0, qv = q[0], q[1:]
        dy[0] = -0.5 * qv @ w_rel
        dy[1:4] = 0.5 * (q0 * w_rel + np.cross(qv, w_rel))
        return dy

    q0 = quaternion_from_dcm(a_123(ALPHA0))
    w0 = omega_from_euler_rates(ALPHA0, RATES0, N)
    # each rod starts on its initial magnetisation curve, from (0, 0) to the H it is in at t = 0
    h0 = [(dcm_from_quaternion(q0) @ _field_and_rate(model, 0.0)[0]) @ r.axis / MU0_H_M for r in rods]
    b0 = [solve_ivp(lambda h, b, r=r, up=h1 >= 0: [slope(r, h, up, b[0])], (0.0, h1), [0.0], rtol=1e-13,
                    atol=1e-16).y[0, -1] for r, h1 in zip(rods, h0, strict=True)]
    y0 = np.concatenate([q0, w0, b0])
    sol = solve_ivp(rhs, (0.0, t[-1]), y0, method="DOP853", t_eval=t, rtol=REFERENCE_RTOL, atol=REFERENCE_RTOL * 1e-2)
    assert sol.success
    return sol.y.T


def _angle_between_attitudes(qa, qb):
    """Rotation angle (rad) between two attitudes given by quaternions (up to sign)."""
    dot = np.abs(np.sum(qa * qb, axis=1)) / (np.linalg.norm(qa, axis=1) * np.linalg.norm(qb, axis=1))
    return 2 * np.arccos(np.clip(dot, 0.0, 1.0))


@pytest.mark.parametrize(("rods", "orbits"), [((), 0.5), pytest.param((ROD_X, ROD_Y), 1.0, marks=pytest.mark.slow)],
                         ids=["magnet", "magnet-and-rods"])
def test_magnet_and_rods_against_an_independent_integration(rods, orbits):
    t = np.linspace(0.0, orbits * ORBIT.period_s, int(400 * orbits) + 1)
    magnet = [0.0, 0.0, 0.05]
    h = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, rtol=REFERENCE_RTOL,
                           magnetics=magnetics(DIPOLE, magnet, rods))
    assert h.success
    ref = _reference(DIPOLE, CUBESAT, magnet, rods, t)
    assert np.max(_angle_between_attitudes(h.quaternion, ref[:, :4])) < REFERENCE_RAD
    assert np.max(np.abs(h.omega_rad_s - ref[:, 4:7])) < REFERENCE_RAD * N * 10
    if rods:
        assert np.max(np.abs(h.magnetics.rod_b_t - ref[:, 7:])) < ROD_B_T
        assert np.max(np.abs(h.magnetics.rod_b_t)) > 0.002  # the rods took part
        without = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, rtol=REFERENCE_RTOL,
                                     magnetics=magnetics(DIPOLE, magnet))
        assert np.max(_angle_between_attitudes(h.quaternion, without.quaternion)) > 1e3 * REFERENCE_RAD


def test_the_magnet_makes_the_difference():
    # the same run without the magnet differs by far more than the reference tolerance: the check can fail
    t = np.linspace(0.0, ORBIT.period_s, 201)
    with_magnet = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, magnetics=magnetics(DIPOLE, [0, 0, 0.05]))
    without = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t)
    assert np.max(_angle_between_attitudes(with_magnet.quaternion, without.quaternion)) > 0.1


def _assert_same(a, b):
    for name in ("time_s", "alpha_rad", "alpha_dot_rad_s", "omega_rad_s", "torque_n_m", "quaternion"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.diagnostics == b.diagnostics


@pytest.mark.parametrize("field", [DIPOLE, IGRF], ids=["dipole", "igrf"])
def test_zero_volume_rods_and_no_magnet_are_todays_run_exactly(field):
    t = np.linspace(0.0, 3 * ORBIT.period_s, 301)
    probe = hysteresis_rod([0.0, 0.6, 0.8], 0.0, 12.0, 0.004, 0.027)
    plain = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t)
    probed = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, magnetics=magnetics(field, [0, 0, 0], [probe]))
    _assert_same(plain, probed)
    assert plain.magnetics is None and probed.magnetics.probe.tolist() == [True]
    assert set(probed.columns()) - set(plain.columns()) == {"field_body_x_t", "field_body_y_t", "field_body_z_t",
                                                           "rod_1_b_t", "rod_1_h_a_m"}


def test_zero_volume_rods_beside_a_magnet_change_nothing():
    t = np.linspace(0.0, 2 * ORBIT.period_s, 201)
    probe = hysteresis_rod([1.0, 0.0, 0.0], 0.0, 12.0, 0.004, 0.027)
    alone = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, magnetics=magnetics(DIPOLE, [0, 0, 0.1]))
    probed = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, magnetics=magnetics(DIPOLE, [0, 0, 0.1], [probe]))
    _assert_same(alone, probed)
    assert np.array_equal(alone.magnetics.field_body_t, probed.magnetics.field_body_t)


def test_rods_stay_inside_their_limiting_loop_and_move_with_h():
    t = np.linspace(0.0, 3 * ORBIT.period_s, 20001)
    rods = (ROD_X, ROD_Y, hysteresis_rod([1.0, 1.0, 0.0], 5e-8, 8.0, 0.006, 0.02))
    h = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, magnetics=magnetics(IGRF, [0, 0, 0.2], rods))
    assert h.success
    m = h.magnetics
    slack = 1e-9  # T: the integration's error on B (rtol 3e-13 of Bs per step, over ~1e5 steps)
    for j, rod in enumerate(rods):
        b, hh = m.rod_b_t[:, j], m.rod_h_a_m[:, j]
        desc, asc = limiting_loop(rod, hh)
        assert np.all(b <= desc + slack) and np.all(b >= asc - slack)
        # B moves with H: on every sample interval between two others with H moving the same way (no reversal
        # of H inside it, at ~0.9 s spacing), B moved the same way as H (or stood)
        dh, db = np.diff(hh), np.diff(b)
        steady = np.zeros(dh.size, dtype=bool)
        steady[1:-1] = (np.sign(dh[:-2]) == np.sign(dh[1:-1])) & (np.sign(dh[1:-1]) == np.sign(dh[2:]))
        assert np.mean(steady) > 0.9
        assert np.all((db * np.sign(dh))[steady] >= -slack)
        assert np.ptp(b) > 0.2 * rod.saturation_t  # it went round real loops
    # H is the field along the axis over mu0, and the field is A B_LVLH
    a = dcm_from_quaternion(h.quaternion)
    field = np.einsum("nij,nj->ni", a, IGRF.igrf().field_lvlh(t, ORBIT))
    assert np.max(np.abs(m.field_body_t - field)) < 1e-10 * np.max(np.abs(field))
    assert np.allclose(m.rod_h_a_m[:, 0], m.field_body_t[:, 0] / MU0_H_M, rtol=1e-15, atol=0)


def test_the_run_uses_the_full_copy_with_the_magnetics_block():
    t = np.linspace(0.0, 100.0, 3)
    prep = nonlinear.prepare_run(CUBESAT, ORBIT, ALPHA0, RATES0, t, "gravity_gradient", 1e-10, 1000,
                                 magnetics=magnetics(DIPOLE, [0, 0, 0.1], [ROD_X]))
    assert kernels.rhs_kind(prep.ext.ext) == kernels.KIND_FULL and prep.ext.ext.size > kernels.N_EXT
    assert prep.y0.size == 8 and prep.ext.extra_states == 1


def test_magnetics_needs_a_circular_orbit():
    with pytest.raises(InputError, match="magnetics needs a circular orbit in the nonlinear simulation: expected "
                                         "eccentricity 0, found 0.1"):
        simulate_nonlinear(CUBESAT, eccentric_orbit(eccentricity=0.1, perigee_altitude_m=500e3), ALPHA0, RATES0,
                           [0.0, 10.0], magnetics=magnetics(DIPOLE, [0, 0, 0.1]))


def test_magnetics_in_principal_axes_turns_the_magnet_and_the_rods():
    from core.magnetics.simulation import MAX_RODS, magnetics_in_principal_axes

    d = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # v_P = D v_G
    turned = magnetics_in_principal_axes(magnetics(DIPOLE, [0.1, 0.0, 0.2], [ROD_X]), d)
    assert np.allclose(turned.magnet_a_m2, [0.0, -0.1, 0.2]) and np.allclose(turned.rods[0].axis, [0.0, -1.0, 0.0])
    assert turned.rods[0].coercivity_a_m == ROD_X.coercivity_a_m
    with pytest.raises(InputError, match=f"rods: expected at most {MAX_RODS} rods, found {MAX_RODS + 1}"):
        magnetics(DIPOLE, [0, 0, 0], [ROD_X] * (MAX_RODS + 1))


def test_a_batch_runs_the_same_magnetics():
    from core.simulation.batch import simulate_batch

    t = np.linspace(0.0, ORBIT.period_s, 101)
    mag = magnetics(IGRF, [0, 0, 0.1], [ROD_X, ROD_Y])
    alone = simulate_nonlinear(CUBESAT, ORBIT, ALPHA0, RATES0, t, magnetics=mag)
    runs = simulate_batch(CUBESAT, ORBIT, np.stack([ALPHA0, ALPHA0]), RATES0, t, workers=2, magnetics=mag)
    for h in runs:
        _assert_same(alone, h)
        assert np.array_equal(alone.magnetics.rod_b_t, h.magnetics.rod_b_t)
