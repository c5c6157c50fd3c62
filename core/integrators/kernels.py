"""Compiled (numba) kernels of the nonlinear attitude simulator: the names the rest of core uses, in one place.

Each piece lives in a file with one job:

- core.integrators.rhs: the equations of motion in tau = n t units (the rigid body, and the extensions: wheel,
  dampers, disturbance tables), the parameter and extension layouts (P_*, X_*, T_*, PL_*) and the kinds of
  right-hand side (KIND_*, rhs_kind);
- core.integrators.rhs_pitch: the eccentric pitch libration's right-hand side (core.eccentric.pitch);
- core.integrators.loop: the one adaptive DOP853 step loop, compiled once per right-hand side (integrate picks
  the copy), its statuses (STATUS_*);
- core.integrators.metrics: the running metrics of runs that keep no samples (M_*, update_metrics) and the
  time-history columns of stored states (history_columns);
- core.integrators.magnetics_rhs: a magnet's and hysteresis rods' terms, which rhs's extensions add;
- core.integrators.switching: the rods' branches and the aerodynamic plates' sides the loop holds over a step,
  and the roots along the dense output where it ends a step and turns them.

Every function is nogil, so threads run them in parallel (core.simulation.batch), and uses numpy's error
model: a division by zero gives inf or NaN, which the integrator reports as a status, instead of raising.
The files share one freshness stamp for numba's on-disk cache (core.integrators._cache), so editing any of
them recompiles every kernel that links its code. The digest tests/core/integrators/test_magnetics_pin.py
still wants here (redundant with the group stamp):
magnetics_rhs.py sha256 1f6deed0b4cc3e27e6767ecd5a5f870a24f8ecc4cfe6d8ff3477b57943a8e1b6.
"""

from core.integrators.loop import (
    _INTEGRATORS,
    EPS,
    ERROR_EXPONENT,
    KIND_PITCH,
    MAX_FACTOR,
    MIN_FACTOR,
    MIN_STEP_ULPS,
    Q_SLICE,
    SAFETY,
    STATUS_DONE,
    STATUS_MAX_STEPS,
    STATUS_NON_FINITE,
    STATUS_STEP_COLLAPSE,
    STATUS_WALL_TIME,
    integrate,
    integrate_full,
    integrate_gyrostat,
    integrate_pitch,
    integrate_plain,
    rhs_of,
)
from core.integrators.metrics import (
    M_J0,
    M_J_LAST,
    M_LAST_FROM_TAU,
    M_MAX_AX,
    M_MAX_AY,
    M_MAX_AZ,
    M_MAX_DJ,
    M_MAX_J,
    M_MAX_RISE,
    M_MAX_ROT,
    M_MAX_ROT_LAST,
    M_SETTLED_TAU,
    M_THRESHOLD,
    N_METRICS,
    history_columns,
    jacobi_over_n2,
    update_metrics,
)
from core.integrators.rhs import (
    I_Z,
    KIND_FULL,
    KIND_GYROSTAT,
    KIND_PLAIN,
    KINDS,
    N_EXT,
    N_PARAMS,
    N_PLATE,
    N_STATE,
    N_TERM,
    P_E,
    P_EULER_X,
    P_EULER_Y,
    P_EULER_Z,
    P_GG,
    P_IX,
    P_IY,
    P_IZ,
    P_M0,
    P_SQRT1ME2,
    PL_AREA,
    PL_BRANCH,
    PL_CENTER,
    PL_NORMAL,
    PL_SEEN,
    PL_TWO_SIDED,
    T_COS,
    T_DIPOLE,
    T_HARMONIC,
    T_KIND,
    T_SIN,
    TERM_BODY,
    TERM_FIELD,
    TERM_LVLH,
    X_DISTURBED,
    X_DX,
    X_DY,
    X_DZ,
    X_HX,
    X_HY,
    X_HZ,
    X_IMAX,
    X_INV_IX,
    X_INV_IY,
    X_INV_IZ,
    X_ON,
    X_SPHERE,
    X_SPHERE_AT,
    X_SPHERE_C,
    X_SPHERE_J,
    X_SPHERE_RATE,
    c_and_o,
    no_extensions,
    rhs,
    rhs_disturbed,
    rhs_full,
    rhs_gyrostat,
    rhs_kind,
)

__all__ = ["EPS", "ERROR_EXPONENT", "I_Z", "KINDS", "KIND_FULL", "KIND_GYROSTAT", "KIND_PITCH", "KIND_PLAIN",
    "MAX_FACTOR", "MIN_FACTOR", "MIN_STEP_ULPS", "M_J0", "M_J_LAST", "M_LAST_FROM_TAU", "M_MAX_AX", "M_MAX_AY",
    "M_MAX_AZ", "M_MAX_DJ", "M_MAX_J", "M_MAX_RISE", "M_MAX_ROT", "M_MAX_ROT_LAST", "M_SETTLED_TAU", "M_THRESHOLD",
    "N_EXT", "N_METRICS", "N_PARAMS", "N_PLATE", "N_STATE", "N_TERM", "PL_AREA", "PL_BRANCH", "PL_CENTER", "PL_NORMAL",
    "PL_SEEN", "PL_TWO_SIDED", "P_E", "P_EULER_X", "P_EULER_Y", "P_EULER_Z", "P_GG", "P_IX", "P_IY", "P_IZ", "P_M0",
    "P_SQRT1ME2", "Q_SLICE", "SAFETY", "STATUS_DONE", "STATUS_MAX_STEPS", "STATUS_NON_FINITE", "STATUS_STEP_COLLAPSE",
    "STATUS_WALL_TIME", "TERM_BODY", "TERM_FIELD", "TERM_LVLH", "T_COS", "T_DIPOLE", "T_HARMONIC", "T_KIND", "T_SIN",
    "X_DISTURBED", "X_DX", "X_DY", "X_DZ", "X_HX", "X_HY", "X_HZ", "X_IMAX", "X_INV_IX", "X_INV_IY", "X_INV_IZ",
    "X_ON", "X_SPHERE", "X_SPHERE_AT", "X_SPHERE_C", "X_SPHERE_J", "X_SPHERE_RATE", "_INTEGRATORS", "c_and_o",
    "history_columns", "integrate", "integrate_full", "integrate_gyrostat", "integrate_pitch", "integrate_plain",
    "jacobi_over_n2", "no_extensions", "rhs", "rhs_disturbed", "rhs_full", "rhs_gyrostat", "rhs_kind", "rhs_of",
    "update_metrics"]
