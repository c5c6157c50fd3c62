"""Compiled (numba) integration of the nonlinear attitude dynamics.

kernels: equations of motion, adaptive DOP853 with 7th-order dense output, running metrics and
history columns (one module, so numba's cache can never go stale); dop853_tableau: the
Dormand-Prince 8(5,3) coefficients; clock: the monotonic clock the integrators read for their
wall-clock deadline; metrics_vector: the running-metrics vector's constructor (plain numpy).
Compiled with cache=True (NUMBA_CACHE_DIR is honoured).
"""
