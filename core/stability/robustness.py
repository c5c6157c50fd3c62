"""Robustness of a design: everything at once (:func:`robustness`).

The analyses live in their own modules:

* core.stability.k_plane: margins in the Kx-Ky plane (distances to each boundary, signed margin).
* core.body.inertia_tolerance: the largest relative error of the moments that keeps the verdict.
* core.stability.bounded_motion: the largest initial angles from which the nonlinear motion stays bounded.
* core.stability.linear_validity: the amplitudes at which the pitch and roll-yaw frequencies depart
  from the linear model.

Units: kg m^2, rad, rad/s, s. K parameters are dimensionless.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from core.body.inertia import k_parameters, principal_moments
from core.body.inertia_tolerance import EPS_TOL, InertiaTolerance, inertia_tolerance
from core.errors import InputError
from core.orbit import Orbit
from core.stability.bounded_motion import (
    ANGLE_TOL_RAD,
    AXES,
    BOUNDED_ORBITS,
    BOUNDED_THRESHOLD_RAD,
    BoundedAngles,
    bounded_initial_angles,
)
from core.stability.classification import StabilityResult, classify
from core.stability.k_plane import KPlaneMargins, k_plane_margins
from core.stability.linear_validity import (
    PITCH_REL_ERROR,
    PitchLinearValidity,
    RollYawLinearValidity,
    pitch_linear_validity,
    roll_yaw_linear_validity,
)

FloatArray = npt.NDArray[np.float64]

__all__ = ["RobustnessReport", "robustness", "roll_yaw_or_note"]


@dataclass(frozen=True)
class RobustnessReport:
    """All robustness measures of one design (simulation parts None when not requested).

    Attributes
    ----------
    moments_kg_m2 : (3,) array  Principal moments Ix, Iy, Iz (kg m^2).
    stability : StabilityResult  The linear verdict and region (core.stability.classification.classify).
    margins : KPlaneMargins  Distances to the boundaries in the Kx-Ky plane.
    inertia : InertiaTolerance  Largest relative error of the moments that keeps the verdict.
    bounded : BoundedAngles or None  Bounded-motion angles (simulate only).
    pitch : PitchLinearValidity or None  None when not simulated or pitch does not oscillate.
    pitch_note : str or None  Why ``pitch`` is None although simulated.
    roll_yaw : RollYawLinearValidity or None  None when not simulated or not applicable.
    roll_yaw_note : str or None  Why ``roll_yaw`` is None although simulated.
    """

    moments_kg_m2: FloatArray
    stability: StabilityResult
    margins: KPlaneMargins
    inertia: InertiaTolerance
    bounded: BoundedAngles | None
    pitch: PitchLinearValidity | None
    pitch_note: str | None
    roll_yaw: RollYawLinearValidity | None = None
    roll_yaw_note: str | None = None


def robustness(moments: npt.ArrayLike, orbit: Orbit | None = None, *, simulate: bool = True,
               threshold_rad: float = BOUNDED_THRESHOLD_RAD, orbits: float = BOUNDED_ORBITS,
               angle_tol_rad: float = ANGLE_TOL_RAD, axes: Sequence[str] = AXES, eps_tol: float = EPS_TOL,
               rel_error: float = PITCH_REL_ERROR) -> RobustnessReport:
    """K-plane margins, inertia tolerance and (with ``simulate`` and an orbit) the simulation measures.

    Parameters
    ----------
    moments : (3,) array  Principal moments Ix, Iy, Iz (kg m^2).
    orbit : Orbit or None  Circular orbit; needed when ``simulate``.
    simulate : bool  Also run the nonlinear measures (bounded angles, linear validity).
    threshold_rad : float  Bound on |alpha| for bounded motion (rad).
    orbits : float  Simulated time of each bounded-motion run (orbits).
    angle_tol_rad : float  Bisection tolerance on the bounded initial angles (rad).
    axes : sequence of str  Axes of the bounded-motion search, of core.stability.bounded_motion.AXES.
    eps_tol : float  Bisection tolerance on the inertia tolerance eps (dimensionless).
    rel_error : float  Relative frequency error at which the linear model counts as off.

    The pitch validity is skipped, with a note, when pitch does not oscillate (Kz <= 0); the
    roll-yaw validity likewise when the roll-yaw pair is not two stable oscillations.
    """
    m = principal_moments(moments)
    kx, ky, kz = (float(v) for v in k_parameters(*m))
    stability = classify(kx, ky, kz)
    margins = k_plane_margins(kx, ky, kz)
    inertia = inertia_tolerance(m, eps_tol=eps_tol)
    bounded = pitch = note = roll_yaw = ry_note = None
    if simulate:
        if orbit is None:
            raise InputError("simulation measures need an orbit: expected a circular Orbit, found None")
        bounded = bounded_initial_angles(m, orbit, threshold_rad=threshold_rad, orbits=orbits,
                                         angle_tol_rad=angle_tol_rad, axes=tuple(axes))
        if kz > 0:
            pitch = pitch_linear_validity(m, orbit, rel_error=rel_error)
        else:
            note = f"pitch does not oscillate (Kz = {kz:.6g} <= 0): no pitch frequency to compare"
        roll_yaw, ry_note = roll_yaw_or_note(m, orbit, rel_error)
    return RobustnessReport(m, stability, margins, inertia, bounded, pitch, note, roll_yaw, ry_note)


def roll_yaw_or_note(moments: npt.ArrayLike, orbit: Orbit,
                     rel_error: float = PITCH_REL_ERROR) -> tuple[RollYawLinearValidity | None, str | None]:
    """(RollYawLinearValidity, None), or (None, why) when it does not apply to this design."""
    try:
        return roll_yaw_linear_validity(moments, orbit, rel_error=rel_error), None
    except InputError as e:
        return None, f"roll-yaw linear validity not applicable: {e}"
