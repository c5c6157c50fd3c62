"""Named tolerances for core tests, each with its reason."""

from functools import partial

import numpy as np

ROUNDING = 1e-12
"""Closed-form results computed in float64 with a handful of operations: ~1e3 ulp of slack."""

EIGEN_RTOL = 1e-10
"""numpy's eig on a well-conditioned 6x6 (distinct roots) vs analytic roots, relative to n."""

ROTATION = 1e-13
"""Orthonormality and round trips of 3x3 rotations built from trig functions."""

assert_rounding = partial(np.testing.assert_allclose, rtol=ROUNDING, atol=ROUNDING)
