"""A gyrostat about LVLH: a constant-momentum wheel and a damper, its linear model (re-exported here).

Model (PHYSICS.md, "Extensions: wheel, dampers"): a rigid body of principal moments Ix, Iy, Iz
(body axes), a wheel of constant stored momentum h (N m s, body axes), and optionally a damper:

* ``RateDamper``: torque -D omega_rel, D = diag(dx, dy, dz) (N m s), omega_rel the body rate
  relative to LVLH (an idealised eddy-current or rate damper);
* ``SphericalDamper``: an inner sphere of inertia Jd (kg m^2) and inertial rate omega_d (body
  components), coupled by the viscous torque c (omega_d - omega) on the body. It adds no GG torque
  and its inertia is not part of the body's.

Equations (omega inertial, body components; ' = time derivative of body components):

    I omega' + omega x (I omega + h) = 3 n^2 c x (I c) + M_d
    sphere: Jd (omega_d' + omega x omega_d) = -c (omega_d - omega)

The sphere's state is s = omega_d - omega (rad/s), zero at the nominal attitude:
    s' = -(c / Jd) s - omega x s - omega'.

State of the linear model: x = [ax, ay, az, ax', ay', az'] (rad, rad/s),
followed by [sx, sy, sz] (rad/s) for the spherical damper: 6 states, or 9.

Only h = (0, 0, hz) keeps the nominal attitude (body axes on LVLH) an equilibrium: the wheel
term n e3 x h vanishes only then. Other wheels move the equilibria (core.gyrostat.equilibria).

The model is split by subject; this module re-exports it whole (the nonlinear reference right-hand sides
and the Jacobi integral the tests check the compiled kernels with are tests/reference/gyrostat.py):

* core.gyrostat.inputs: the wheel and the dampers (types, checks, ranges);
* core.gyrostat.linear: the linear model, its modes and verdicts;
* core.gyrostat.conditions: the undamped gyrostat's stability conditions and map;
* core.gyrostat.stiff: the eigenvalues with a stiff damper (slow-fast split, energy balance).
"""



from core.gyrostat.conditions import (  # noqa: F401 (re-exported)
    CONDITION_EXPRESSIONS,
    GyrostatConditions,
    gyrostat_condition_values,
    gyrostat_conditions,
    gyrostat_mode_codes,
    gyrostat_stability_map,
)
from core.gyrostat.inputs import (  # noqa: F401 (re-exported)
    DAMPER_COEFFICIENT_RANGE,
    DAMPER_INERTIA_RANGE,
    DIAGONAL_RTOL,
    STATE_NAMES_DAMPER,
    WHEEL_PARAMETER,
    DamperCoefficientRangeError,
    DamperError,
    DamperInertiaRangeError,
    RateDamper,
    RateDamperCoefficientRangeError,
    SphericalDamper,
    WheelNotAlongPitchError,
    check_damper,
    check_damper_for_body,
    check_pitch_wheel,
    check_wheel,
    damper_in_principal_axes,
    rate_damper,
    spherical_damper,
    state_count,
    state_names,
    wheel_parameter,
)
from core.gyrostat.linear import (  # noqa: F401 (re-exported)
    EIGEN_TOL,
    SETTLING_FACTOR,
    SETTLING_FRACTION,
    DampedMode,
    EigenConditioning,
    GyrostatLinearModel,
    block_states,
    cross_matrix,
    damped_modes,
    gyrostat_block_eigenvalues,
    gyrostat_linear_model,
    gyrostat_state_matrix,
    modes_from_eigenpairs,
    rigid_damped_modes,
    torque_input_matrix,
    verdict_from_eigenvalues,
    with_damper,
)
from core.gyrostat.stiff import STIFF_RATIO, StiffDamperError  # noqa: F401 (re-exported)
