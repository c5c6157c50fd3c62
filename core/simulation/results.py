"""Result objects of time-history computations (frozen; integrator trouble is data)."""

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class TimeHistory:
    """Sampled attitude motion relative to LVLH.

    Attributes
    ----------
    success : bool  False when the integrator stopped early; the arrays then hold the samples
        reached so far.
    status : int  0 finished, -1 integrator failure (message says why).
    message : str
    model : str  ``linear`` or ``nonlinear``.
    torque : str  ``gravity_gradient`` or ``none``.
    time_s : (N,) array  Sample times (s).
    alpha_rad : (N, 3)  1-2-3 Euler angles of body relative to LVLH (rad).
    alpha_dot_rad_s : (N, 3)  Their rates (rad/s).
    omega_rad_s : (N, 3)  Inertial angular velocity in body axes (rad/s).
    torque_n_m : (N, 3)  GG torque in body axes (N m); zeros for torque ``none``.
    jacobi_j : (N,) or None  Jacobi integral (J), nonlinear model on a circular orbit.
    quaternion : (N, 4) or None  Scalar-first quaternion of A_B/LVLH (nonlinear model).
    diagnostics : dict  Integrator counters and accuracy measures.
    magnetics : core.magnetics.simulation.MagneticsHistory or None  The field in body axes and each
        hysteresis rod's B and H, for a run with magnetics.
    """

    success: bool
    status: int
    message: str
    model: str
    torque: str
    time_s: np.ndarray
    alpha_rad: np.ndarray
    alpha_dot_rad_s: np.ndarray
    omega_rad_s: np.ndarray
    torque_n_m: np.ndarray
    jacobi_j: np.ndarray | None = None
    quaternion: np.ndarray | None = None
    diagnostics: dict = field(default_factory=dict)
    magnetics: Any = None

    def columns(self) -> dict[str, npt.NDArray[np.float64]]:
        """Equal-length named columns (the service's ``series``), contiguous float64 arrays."""
        cols = {"time_s": self.time_s}
        for i, ax in enumerate("xyz"):
            cols[f"alpha_{ax}_rad"] = self.alpha_rad[:, i]
        for i, ax in enumerate("xyz"):
            cols[f"alpha_dot_{ax}_rad_s"] = self.alpha_dot_rad_s[:, i]
        for i, ax in enumerate("xyz"):
            cols[f"omega_{ax}_rad_s"] = self.omega_rad_s[:, i]
        for i, ax in enumerate("xyz"):
            cols[f"torque_{ax}_n_m"] = self.torque_n_m[:, i]
        if self.jacobi_j is not None:
            cols["jacobi_j"] = self.jacobi_j
        if self.magnetics is not None:
            cols.update(self.magnetics.columns())
        return {k: np.ascontiguousarray(v, dtype=float) for k, v in cols.items()}
