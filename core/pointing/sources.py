"""Sources of the ECSS budget besides the orbit-periodic torques: ensemble scale factors and random torque noise.

* A **scale** is the amplitude factor f of one disturbance across the ensemble (the population of
  spacecraft, or of missions, the budget is for): the member's torque is f times the nominal one.
  :class:`UniformScale` (f uniform in [low, high]) and :class:`NormalScale` (f normal); a disturbance
  without one has f = 1 exactly. :func:`with_scale` attaches a scale to any disturbance model
  (:class:`ScaledDisturbance`, which behaves as the nominal disturbance, f = 1, everywhere else).
* :class:`RandomBodyTorque` is stationary Gaussian torque noise in body axes with one-sided power
  spectral density S (N^2 m^2 / Hz): the variance of the torque in a band [f1, f2] is S (f2 - f1).
  With a corner frequency fc it is first-order (Markov) noise, S / (1 + (f / fc)^2). It has no
  deterministic part: its harmonics are empty and its nominal torque is zero, so the steady budget
  reports it as zero and only the statistics (core.pointing.statistics) see it.
"""

import math
from dataclasses import replace
from typing import Any

import numpy as np
import numpy.typing as npt

from core._records import frozen_dataclass
from core._validate import finite_array, finite_float, positive_float
from core.disturbances.models import (
    AerodynamicTorque,
    ConstantTorque,
    HarmonicTorque,
    IgrfMagneticTorque,
    MagneticDipoleTorque,
    TabulatedFieldTorque,
)
from core.disturbances.models import in_principal_axes as _model_in_principal_axes
from core.errors import InputError

SCALE_KINDS = ("uniform", "normal")
MAX_CORNER_FREQUENCY_HZ = 1e3
"""Highest corner frequency of Markov noise (Hz): far above any attitude mode (~1e-3 Hz)."""


@frozen_dataclass
class UniformScale:
    """Ensemble factor f uniform in [low, high] (dimensionless): mean (low + high) / 2, std (high - low) / sqrt(12)."""

    low: float
    high: float
    kind: str = "uniform"

    @property
    def mean(self) -> float:
        return 0.5 * (self.low + self.high)

    @property
    def variance(self) -> float:
        return (self.high - self.low) ** 2 / 12.0

    @property
    def second_moment(self) -> float:
        """E[f^2] = mean^2 + variance."""
        return self.mean**2 + self.variance

    @property
    def bounded(self) -> bool:
        return True

    @property
    def bounds(self) -> tuple[float, float]:
        return (self.low, self.high)

    def ppf(self, u: npt.ArrayLike) -> np.ndarray:
        """Inverse CDF at probabilities u in (0, 1)."""
        return self.low + (self.high - self.low) * np.asarray(u, dtype=float)


@frozen_dataclass
class NormalScale:
    """Ensemble factor f normal with the given mean and std (dimensionless); unbounded."""

    mean: float
    std: float
    kind: str = "normal"

    @property
    def variance(self) -> float:
        return self.std**2

    @property
    def second_moment(self) -> float:
        return self.mean**2 + self.std**2

    @property
    def bounded(self) -> bool:
        return False

    @property
    def bounds(self) -> tuple[float, float]:
        return (-math.inf, math.inf)

    def ppf(self, u: npt.ArrayLike) -> np.ndarray:
        from scipy.special import ndtri

        return self.mean + self.std * ndtri(np.asarray(u, dtype=float))


Scale = UniformScale | NormalScale


def scale_distribution(kind: str, **params: float) -> Scale:
    """A checked scale: ``scale_distribution("uniform", low=0.5, high=1.5)`` or ``("normal", mean=1, std=0.1)``.

    Raises InputError naming the parameter (low <= high, std >= 0, finite numbers).
    """
    if kind == "uniform":
        if set(params) != {"low", "high"}:
            raise InputError(f"a uniform scale takes low and high, found {sorted(params)}")
        low, high = finite_float(params["low"], "scale.low"), finite_float(params["high"], "scale.high")
        if not low <= high:
            raise InputError(f"a uniform scale needs low <= high, found low {low:g} and high {high:g}")
        return UniformScale(low, high)
    if kind == "normal":
        if set(params) != {"mean", "std"}:
            raise InputError(f"a normal scale takes mean and std, found {sorted(params)}")
        mean, std = finite_float(params["mean"], "scale.mean"), finite_float(params["std"], "scale.std")
        if std < 0.0:
            raise InputError(f"a normal scale needs std >= 0, found {std:g}")
        return NormalScale(mean, std)
    raise InputError(f"scale kind must be one of {', '.join(SCALE_KINDS)}, found {kind!r}")


@frozen_dataclass
class RandomBodyTorque:
    """Stationary Gaussian torque noise in body axes (see the module docstring).

    Attributes
    ----------
    psd_n2_m2_per_hz : (3, 3)  One-sided spectral density matrix of the torque (N^2 m^2 / Hz), symmetric
        positive semi-definite; diagonal (Sx, Sy, Sz) when given per axis, full once turned between axes.
    corner_frequency_hz : float or None  fc of first-order noise (Hz); None: white.
    """

    psd_n2_m2_per_hz: np.ndarray
    corner_frequency_hz: float | None = None
    name: str = ""
    kind: str = "random_body"

    def harmonics(self, orbit: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """No deterministic part: the steady budget sees no torque."""
        return {}

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        """The nominal (mean) torque, zero (N m); a noise realisation is drawn by the caller."""
        return np.zeros(np.shape(np.asarray(t_s, dtype=float)) + (3,))


def random_body_torque(psd_n2_m2_per_hz: npt.ArrayLike, corner_frequency_hz: float | None = None,
                       name: str = "") -> RandomBodyTorque:
    """A RandomBodyTorque from per-axis PSDs [Sx, Sy, Sz] >= 0 (N^2 m^2 / Hz) or a 3x3 PSD matrix.

    corner_frequency_hz : positive, at most MAX_CORNER_FREQUENCY_HZ, or None (white noise).
    """
    s = np.asarray(psd_n2_m2_per_hz, dtype=float)
    if s.shape == (3,):
        s = finite_array(s, "psd_n2_m2_per_hz", shape=(3,))
        if np.any(s < 0):
            raise InputError(f"psd_n2_m2_per_hz must be >= 0 on every axis, found {s.tolist()}")
        s = np.diag(s)
    else:
        s = finite_array(s, "psd_n2_m2_per_hz", shape=(3, 3))
        if not np.allclose(s, s.T, rtol=1e-12, atol=1e-300):
            raise InputError("psd_n2_m2_per_hz must be a symmetric 3x3 matrix, found an asymmetric one")
        s = 0.5 * (s + s.T)
        if float(np.min(np.linalg.eigvalsh(s))) < -1e-12 * max(float(np.max(np.abs(s))), 1e-300):
            raise InputError("psd_n2_m2_per_hz must be positive semi-definite, found a negative eigenvalue")
    fc = None
    if corner_frequency_hz is not None:
        fc = positive_float(corner_frequency_hz, "corner_frequency_hz")
        if fc > MAX_CORNER_FREQUENCY_HZ:
            raise InputError(f"corner_frequency_hz must be at most {MAX_CORNER_FREQUENCY_HZ:g} Hz, found {fc:g}")
    return RandomBodyTorque(s, fc, name)


@frozen_dataclass
class ScaledDisturbance:
    """A disturbance model with an ensemble scale; everywhere but the statistics it is the nominal model (f = 1).

    ``name``, ``kind``, ``harmonics`` and ``torque_body`` are the nominal disturbance's. The compiled
    simulators dispatch on the model's class: hand them :func:`unscaled` (nominal) or :func:`scaled_member`.
    """

    disturbance: Any
    scale: Any

    @property
    def name(self) -> str:
        return str(getattr(self.disturbance, "name", ""))

    @property
    def kind(self) -> str:
        return str(self.disturbance.kind)

    def harmonics(self, orbit: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        return self.disturbance.harmonics(orbit)

    def torque_body(self, t_s: npt.ArrayLike, dcm: np.ndarray, orbit: Any) -> np.ndarray:
        return self.disturbance.torque_body(t_s, dcm, orbit)

    def __getattr__(self, name: str) -> Any:
        """Every other attribute is the nominal model's (its parameters, an IGRF model's ``tabulated``)."""
        inner = self.__dict__.get("disturbance")
        if inner is None or name.startswith("__"):
            raise AttributeError(name)
        return getattr(inner, name)


def with_scale(disturbance: Any, scale: Scale | None) -> Any:
    """The disturbance with an ensemble scale attached; scale None returns it unchanged (f = 1)."""
    if scale is None:
        return disturbance
    if not isinstance(scale, UniformScale | NormalScale):
        raise InputError(f"scale must be a UniformScale or a NormalScale, found {type(scale).__name__}")
    return ScaledDisturbance(unscaled(disturbance), scale)


def scale_of(disturbance: Any) -> Scale | None:
    """The disturbance's ensemble scale, None for f = 1."""
    return disturbance.scale if isinstance(disturbance, ScaledDisturbance) else None


def unscaled(disturbance: Any) -> Any:
    """The nominal model (the scale wrapper removed)."""
    return disturbance.disturbance if isinstance(disturbance, ScaledDisturbance) else disturbance


def scaled_member(disturbance: Any, factor: float) -> Any:
    """The nominal model of one ensemble member, its torque ``factor`` times the nominal one (N m).

    Every model is linear in one amplitude: a constant or harmonic torque in its components, the
    aerodynamic torque in the density, a dipole's torque in the dipole, the noise's PSD in factor^2.
    """
    d = unscaled(disturbance)
    f = finite_float(factor, "factor")
    if isinstance(d, ConstantTorque):
        return replace(d, torque_n_m=f * np.asarray(d.torque_n_m, dtype=float))
    if isinstance(d, HarmonicTorque):
        return replace(d, cos_n_m=f * np.asarray(d.cos_n_m, dtype=float),
                       sin_n_m=f * np.asarray(d.sin_n_m, dtype=float))
    if isinstance(d, AerodynamicTorque):
        if f < 0.0:
            raise InputError(f"an aerodynamic torque scales through its density: expected a factor >= 0, found {f:g}")
        return replace(d, density_kg_m3=f * d.density_kg_m3)
    if isinstance(d, MagneticDipoleTorque | IgrfMagneticTorque | TabulatedFieldTorque):
        return replace(d, dipole_a_m2=f * np.asarray(d.dipole_a_m2, dtype=float))
    if isinstance(d, RandomBodyTorque):
        return replace(d, psd_n2_m2_per_hz=f * f * d.psd_n2_m2_per_hz)
    raise InputError(f"expected a disturbance model of core.disturbances, found {type(d).__name__}")


def in_principal_axes(disturbance: Any, dcm_body_from_given: npt.ArrayLike) -> Any:
    """core.disturbances.in_principal_axes, extended to scaled disturbances and torque noise.

    A torque noise's PSD matrix turns as a covariance: S_P = D S_G D^T (D = dcm_body_from_given).
    """
    if isinstance(disturbance, ScaledDisturbance):
        return replace(disturbance, disturbance=in_principal_axes(disturbance.disturbance, dcm_body_from_given))
    if isinstance(disturbance, RandomBodyTorque):
        d = np.asarray(dcm_body_from_given, dtype=float)
        return replace(disturbance, psd_n2_m2_per_hz=d @ disturbance.psd_n2_m2_per_hz @ d.T)
    return _model_in_principal_axes(disturbance, dcm_body_from_given)
