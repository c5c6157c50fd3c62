"""A design between its given (structure) axes and its principal axes: the request in, the results out.

A tensor or a mass model is given in structure axes G; the service computes in the principal axes P, with
D = dcm_body_from_given (v_P = D v_G, A_P/LVLH = D A_G/LVLH; core.body.body_axes, docs/physics.md#structure-axes).
When a request describes its design in G (body_axes given), every body-axis input is turned into P once, by
:func:`design_in_principal_axes`, and every result is turned back into G once, by :func:`results_in_given_axes`:
the simulator, the pointing budget, the equilibria and the sweeps all go through this pair.
"""

from collections.abc import Sequence
from dataclasses import replace
from typing import Any, cast

import numpy as np
import numpy.typing as npt

from core._records import frozen_dataclass
from core.attitude.frames import euler_123_from_dcm, quaternion_from_dcm
from core.body.body_axes import (
    dcm_to_given,
    history_to_given,
    rates_to_principal,
    vectors_to_given,
    vectors_to_principal,
)
from core.disturbances.models import in_principal_axes
from core.errors import AttitudeError
from core.gyrostat.equilibria import Equilibria
from core.gyrostat.inputs import RateDamper, damper_in_principal_axes, rate_damper
from core.pointing.budget import PointingBudget, budget_in_given_axes
from core.simulation.results import TimeHistory


class PrincipalRatesUndefinedError(AttitudeError):
    """Given-axes angles whose principal-axes 1-2-3 angles are at their singularity (alpha_y = +-90 deg), where
    the principal rates are undefined. alpha_principal_rad holds those angles (rad)."""

    def __init__(self, alpha_principal_rad: np.ndarray):
        self.alpha_principal_rad = alpha_principal_rad
        super().__init__("the principal axes' 1-2-3 angles are at their singularity (alpha_y = +-90 deg, found "
                         f"{np.degrees(alpha_principal_rad[1]):.6g} deg), so their rates are undefined")


@frozen_dataclass
class PrincipalDesign:
    """A design's body-axis inputs in the principal axes (each None, or empty, when not given).

    alpha_rad : (3,) or None  1-2-3 angles of the principal axes relative to LVLH (rad).
    alpha_dot_rad_s : (3,) or None  Their rates (rad/s).
    wheel_momentum_n_m_s : (3,) or None  Wheel momentum, principal components (N m s).
    damper : core.gyrostat RateDamper, SphericalDamper or None  (a rate damper's coefficients about P).
    rate_damping_n_m_s : list of 3 floats or None  Rate-damper coefficients about P (N m s).
    disturbances : tuple of core.disturbances models with their body-axis vectors in P.
    """

    alpha_rad: np.ndarray | None
    alpha_dot_rad_s: np.ndarray | None
    wheel_momentum_n_m_s: np.ndarray | None
    damper: object
    rate_damping_n_m_s: list | None
    disturbances: tuple


def design_in_principal_axes(dcm_body_from_given: npt.ArrayLike, alpha_rad: npt.ArrayLike | None = None,
                             alpha_dot_rad_s: npt.ArrayLike | None = None,
                             wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: object = None,
                             rate_damping_n_m_s: npt.ArrayLike | None = None,
                             disturbances: Sequence[Any] = ()) -> PrincipalDesign:
    """The design's body-axis inputs given in G, in P (see the module docstring), turned in this order.

    Parameters
    ----------
    dcm_body_from_given : (3, 3)  D (dimensionless).
    alpha_rad, alpha_dot_rad_s : (3,) or None  1-2-3 angles of the given axes relative to LVLH (rad) and their
        rates (rad/s): the principal axes' angles and rates (core.body.body_axes.rates_to_principal).
    wheel_momentum_n_m_s : (3,) or None  v_P = D v_G (N m s).
    damper : RateDamper, SphericalDamper or None  core.gyrostat.inputs.damper_in_principal_axes.
    rate_damping_n_m_s : (3,) or None  A rate damper's coefficients about G (N m s), turned as that damper.
    disturbances : core.disturbances models (core.disturbances.models.in_principal_axes).

    Raises PrincipalRatesUndefinedError where the principal angles are at their singularity, and the damper's
    DamperError where a rate damper is not diagonal about P.
    """
    d = dcm_body_from_given
    alpha = rates = None
    if alpha_rad is not None:
        if alpha_dot_rad_s is None:
            raise AttitudeError("the principal axes' rates follow from the given angles and their rates: expected "
                                "alpha_dot_rad_s with alpha_rad, found none")
        alpha, rates = rates_to_principal(alpha_rad, alpha_dot_rad_s, d)
        if not np.all(np.isfinite(rates)):
            raise PrincipalRatesUndefinedError(alpha)
    wheel = None if wheel_momentum_n_m_s is None else vectors_to_principal(wheel_momentum_n_m_s, d)
    rate = None
    if rate_damping_n_m_s is not None:
        turned = cast(RateDamper, damper_in_principal_axes(rate_damper(rate_damping_n_m_s), d))  # rate in, rate out
        rate = list(turned.coefficients_n_m_s)
    return PrincipalDesign(alpha, rates, wheel, damper_in_principal_axes(damper, d), rate,
                           tuple(in_principal_axes(x, d) for x in disturbances))


def equilibria_in_given_axes(result: Equilibria, dcm_body_from_given: npt.ArrayLike) -> Equilibria:
    """The equilibria with their attitudes of the given axes: A_G/LVLH = D^T A_P/LVLH, its quaternion and 1-2-3
    angles, and the wheel in given components (v_G = D^T v_P). Eigenvalues, modes and verdicts do not depend on
    the axes; the state matrices and Hessians stay those of the principal axes."""
    d = np.asarray(dcm_body_from_given, dtype=float)
    out = []
    for e in result.equilibria:
        a = dcm_to_given(e.dcm_body_from_lvlh, d)
        out.append(replace(e, dcm_body_from_lvlh=a, quaternion=quaternion_from_dcm(a),
                           alpha_123_rad=euler_123_from_dcm(a)))
    return replace(result, wheel_momentum_n_m_s=vectors_to_given(result.wheel_momentum_n_m_s, d), equilibria=tuple(out))


def results_in_given_axes(result: Any, dcm_body_from_given: npt.ArrayLike) -> Any:
    """A result of the principal axes turned into the given axes: a TimeHistory
    (core.body.body_axes.history_to_given), a PointingBudget (core.pointing.budget.budget_in_given_axes) or an
    Equilibria (:func:`equilibria_in_given_axes`). Raises TypeError for anything else."""
    if isinstance(result, TimeHistory):
        return history_to_given(result, dcm_body_from_given)
    if isinstance(result, PointingBudget):
        return budget_in_given_axes(result, dcm_body_from_given)
    if isinstance(result, Equilibria):
        return equilibria_in_given_axes(result, dcm_body_from_given)
    raise TypeError(f"expected a TimeHistory, PointingBudget or Equilibria, found {type(result).__name__}")
