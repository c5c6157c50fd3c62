"""ECSS error indices as linear filters of the pointing error e(t) (ECSS-E-ST-60-10C, ESSB-HB-E-003).

e(t) is the linear model's angle vector (rad, body axes). With a window of length dt centred on t
and a separation ds:

* APE (absolute performance error): e(t); gain 1;
* MPE (mean performance error): the window mean m(t) = (1/dt) int_{t-dt/2}^{t+dt/2} e; gain sinc(w dt / 2);
* RPE (relative performance error): e(t) - m(t); gain 1 - sinc(w dt / 2);
* PDE (performance drift error): m(t + ds) - m(t); gain (e^{i w ds} - 1) sinc(w dt / 2);

with sinc(x) = sin(x) / x, so a harmonic e = Re[X e^{i w t}] becomes Re[H(w) X e^{i w t}] exactly and a
constant (w = 0) passes APE and MPE and vanishes from RPE and PDE.
"""

import math

import numpy as np
import numpy.typing as npt

from core._records import frozen_dataclass
from core._validate import positive_float
from core.errors import InputError

INDICES = ("ape", "mpe", "rpe", "pde")
MAX_WINDOW_S = 1e9
"""Longest window or separation (s), ~30 years: beyond it the spectral filters lose all meaning."""


@frozen_dataclass
class IndexSpec:
    """One error index: its name, window dt (s) and separation ds (s); None where the index has none."""

    index: str
    window_s: float | None = None
    separation_s: float | None = None

    @property
    def label(self) -> str:
        parts = [self.index.upper()]
        if self.window_s is not None:
            parts.append(f"window {self.window_s:g} s")
        if self.separation_s is not None:
            parts.append(f"separation {self.separation_s:g} s")
        return ", ".join(parts)


def index_spec(index: str, window_s: float | None = None, separation_s: float | None = None) -> IndexSpec:
    """A checked IndexSpec: APE takes no window; MPE and RPE a window; PDE a window and a separation (s).

    Raises InputError saying which parameter is missing or extra.
    """
    if index not in INDICES:
        raise InputError(f"index must be one of {', '.join(INDICES)}, found {index!r}")
    needs_window = index != "ape"
    needs_separation = index == "pde"
    if needs_window and window_s is None:
        raise InputError(f"{index} needs window_s (s), found none")
    if not needs_window and window_s is not None:
        raise InputError(f"ape is instantaneous: expected no window_s, found {window_s!r}")
    if needs_separation and separation_s is None:
        raise InputError("pde needs separation_s (s), found none")
    if not needs_separation and separation_s is not None:
        raise InputError(f"{index} takes no separation_s, found {separation_s!r}")
    w = None if window_s is None else positive_float(window_s, f"{index} window_s")
    s = None if separation_s is None else positive_float(separation_s, "pde separation_s")
    for name, v in (("window_s", w), ("separation_s", s)):
        if v is not None and v > MAX_WINDOW_S:
            raise InputError(f"{index} {name} must be at most {MAX_WINDOW_S:g} s, found {v:g}")
    return IndexSpec(index, w, s)


def sinc_half(omega_rad_s: npt.ArrayLike, window_s: float) -> np.ndarray:
    """sinc(w dt / 2) = sin(w dt / 2) / (w dt / 2), 1 at w = 0: the moving mean's gain (dimensionless)."""
    return np.sinc(np.asarray(omega_rad_s, dtype=float) * window_s / (2.0 * math.pi))


def gain(spec: IndexSpec, omega_rad_s: npt.ArrayLike) -> np.ndarray:
    """H(i w) of the index (complex, dimensionless) at angular frequencies w (rad/s); see the module docstring."""
    w = np.asarray(omega_rad_s, dtype=float)
    if spec.index == "ape":
        return np.ones(w.shape, dtype=complex)
    assert spec.window_s is not None
    mean = sinc_half(w, spec.window_s)
    if spec.index == "mpe":
        return mean.astype(complex)
    if spec.index == "rpe":
        return (1.0 - mean).astype(complex)
    assert spec.separation_s is not None
    return (np.exp(1j * w * spec.separation_s) - 1.0) * mean
