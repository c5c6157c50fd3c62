"""The pitch libration of an eccentric orbit in time: true anomaly to time since perigee, d/dnu to d/dt.

The pitch equation is solved in the true anomaly nu (core.eccentric.pitch): alpha' = d alpha / d nu (rad/rad).
In time, alpha_dot = d alpha / dt = alpha' nu_dot with nu_dot = sqrt(mu p) / r^2 (rad/s, core.orbit), and
t(nu) since perigee from Kepler's equation (core.orbit.time_since_perigee).
"""

import math

import numpy as np

from core._records import frozen_dataclass
from core._types import FloatArray, Real
from core.eccentric.pitch import pitch_solution
from core.orbit import Orbit, time_since_perigee, true_anomaly_rate


def alpha_dot_from_prime(orbit: Orbit, nu_rad: Real, alpha_prime: Real) -> float | FloatArray:
    """d alpha / dt (rad/s) from d alpha / d nu (rad/rad) at true anomaly nu (rad): alpha' nu_dot(nu).

    A float for a scalar nu, else a contiguous array of nu's shape."""
    rate = true_anomaly_rate(orbit, nu_rad)
    if np.ndim(rate) == 0:
        return float(alpha_prime) * float(rate)
    return np.ascontiguousarray(np.asarray(alpha_prime) * rate)


@frozen_dataclass
class PitchSeries:
    """One orbit of the periodic pitch libration, sampled evenly in the true anomaly.

    true_anomaly_rad : (N,)  nu from 0 to 2 pi (rad).
    time_s : (N,)  Time since perigee (s).
    alpha_z_rad : (N,)  alpha (rad).
    alpha_z_prime : (N,)  d alpha / d nu (rad/rad).
    alpha_dot_z_rad_s : (N,)  d alpha / dt (rad/s).
    """

    true_anomaly_rad: FloatArray
    time_s: FloatArray
    alpha_z_rad: FloatArray
    alpha_z_prime: FloatArray
    alpha_dot_z_rad_s: FloatArray


def pitch_series(kz: float, orbit: Orbit, alpha_prime0: float, samples: int) -> PitchSeries:
    """The pitch solution from alpha(0) = 0, alpha'(0) = alpha_prime0 at `samples` true anomalies over [0, 2 pi],
    in true anomaly and in time (see the module docstring)."""
    nu = np.linspace(0.0, 2.0 * math.pi, samples)
    alpha, alpha_p = pitch_solution(kz, orbit.eccentricity, alpha_prime0, nu)
    rates = alpha_dot_from_prime(orbit, nu, alpha_p)
    return PitchSeries(nu, np.asarray(time_since_perigee(orbit, nu)), alpha, alpha_p, np.asarray(rates))
