"""Compiled (numba) integration of the nonlinear attitude dynamics.

kernels: the names of the compiled pieces in one place (rhs: equations of motion; rhs_pitch: the eccentric
pitch libration's; loop: the one adaptive DOP853 loop with 7th-order dense output; metrics: running metrics
and history columns); dop853_tableau: the Dormand-Prince 8(5,3) coefficients; clock: the monotonic clock the
integrators read for their wall-clock deadline; metrics_vector: the running-metrics vector's constructor
(plain numpy). Compiled with cache=True (NUMBA_CACHE_DIR is honoured); _cache gives the package's files one
freshness stamp, so the cache never keeps code linked from an edited file.
"""

from core.integrators import _cache  # noqa: F401  (installs the cache locators before any kernel is compiled)
