"""The running-metrics vector the compiled integrator fills in metrics mode (no compiled code here).

Layout M_* and its meaning: core.integrators.metrics (update_metrics folds each sample
into it). Kept apart from the kernels because it is plain numpy, built once per run.
"""

import math

import numpy as np

from core.integrators.kernels import M_J0, M_J_LAST, M_LAST_FROM_TAU, M_MAX_RISE, M_SETTLED_TAU, M_THRESHOLD, N_METRICS


def new_metrics(threshold_rad: float = math.inf, last_from_tau: float = math.inf) -> np.ndarray:
    """A metrics vector ready for kernels.update_metrics (NaN Jacobi entries mean not tracked).

    threshold_rad : float  Settling threshold on the rotation from LVLH (rad).
    last_from_tau : float  Start of the "last orbit" window in tau = n t (rad).
    """
    m = np.zeros(N_METRICS)
    m[M_J0] = np.nan
    m[M_J_LAST] = np.nan
    m[M_MAX_RISE] = -np.inf
    m[M_THRESHOLD] = threshold_rad
    m[M_SETTLED_TAU] = np.nan
    m[M_LAST_FROM_TAU] = last_from_tau
    return m
