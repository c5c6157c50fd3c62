"""Type aliases of the numerical core (annotations only; nothing here runs numerics)."""

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
"""An array of float64 values (units as the function's docstring says)."""
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.integer[Any]]
"""Integer codes (verdicts, regions, indices)."""
ComplexArray = npt.NDArray[np.complex128]
Real = float | FloatArray
"""A number or an array of numbers: the functions that broadcast return the same kind."""
Vector = Sequence[float] | FloatArray
"""A few numbers given one by one, such as the principal moments (Ix, Iy, Iz)."""
