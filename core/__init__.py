"""gg-attitude numerical core: numpy, scipy and numba only, SI units, no web imports.

Conventions (docs/physics.md#frames): LVLH x radial outward, y along-track,
z orbit normal; attitude A_B/LVLH = A_123(alpha_x, alpha_y, alpha_z) maps LVLH components
to body components; omega is the inertial angular velocity in body axes.

One package per capability (docs/operations.md, "Module map"):

=================  ==========================================================================
core.body          inertia, principal axes, K parameters, mass models, orientations
core.attitude      rotations, Euler angles, quaternions, other conventions, the GG torque
core.linear        the one linear-system type (StateSpace) and the rigid body's linear model
core.stability     verdicts, regions, the Kx-Ky plane, robustness, many designs at once
core.gyrostat      wheel and damper: linear model, conditions, equilibria, damper tuning
core.eccentric     the periodic pitch libration of an eccentric orbit and the motion about it
core.disturbances  disturbance torque models, their compiled tables, the atmosphere
core.pointing      pointing budgets
core.magnetics     hysteresis rods, a permanent magnet, the field along the orbit, settling
core.simulation    linear and nonlinear time histories, many runs at once
core.sweep         Monte Carlo and grid sweeps
core.integrators   the compiled kernels (DOP853 with dense output)
=================  ==========================================================================

The names below are the public API: ``from core import principal_moments`` works, and loads
only the package that defines the name (so ``import core`` stays cheap).
"""

import importlib
from typing import Any

__version__ = "0.1.0"

_PUBLIC = {
    "core.orbit": ("Orbit", "circular_orbit", "eccentric_orbit"),
    "core.body.inertia": ("principal_moments", "principal_axes", "inertia_from_input", "k_parameters",
                          "moments_from_k"),
    "core.body.mass_models": ("mass_properties", "boom_length_for_target"),
    "core.body.orientations": ("orientations",),
    "core.attitude.gravity_gradient": ("gg_torque", "gg_torque_at_attitude", "gg_torque_linearised"),
    "core.body.design_axes": ("design_in_principal_axes", "results_in_given_axes"),
    "core.linear.state_space": ("StateSpace", "state_space"),
    "core.linear.rigid_body": ("LinearModel", "linear_model"),
    "core.stability.analysis": ("DesignAnalysis", "analyse_design"),
    "core.stability.classification": ("StabilityResult", "classify", "stability_map"),
    "core.stability.batch": ("batch_stability",),
    "core.stability.robustness": ("robustness",),
    "core.gyrostat.linear": ("GyrostatLinearModel", "gyrostat_linear_model"),
    "core.gyrostat.equilibria": ("equilibria",),
    "core.gyrostat.damper_tuning": ("tune_damper",),
    "core.eccentric.pitch": ("periodic_pitch",),
    "core.eccentric.linear": ("linear_model_eccentric",),
    "core.pointing.budget": ("pointing_budget",),
    "core.simulation.nonlinear": ("simulate_nonlinear", "simulate_metrics"),
    "core.simulation.linear": ("simulate_linear",),
    "core.simulation.batch": ("simulate_batch",),
    "core.magnetics.rods": ("hysteresis_rod", "hysteresis_loop"),
    "core.magnetics.field": ("magnetic_field",),
    "core.magnetics.simulation": ("magnetics",),
    "core.magnetics.settling": ("settling",),
}
_HOME = {name: module for module, names in _PUBLIC.items() for name in names}
__all__ = sorted(_HOME) + ["__version__"]


def __getattr__(name: str) -> Any:
    """PEP 562: load the defining package on first use of a public name."""
    module = _HOME.get(name)
    if module is None:
        raise AttributeError(f"module 'core' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
