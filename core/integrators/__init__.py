"""Compiled (numba) integration of the nonlinear attitude dynamics.

kernels: equations of motion, adaptive DOP853 with 7th-order dense output, running metrics and
history columns (one module, so numba's cache can never go stale); dop853_tableau: the
Dormand-Prince 8(5,3) coefficients. Compiled with cache=True (NUMBA_CACHE_DIR is honoured).
"""
