"""/v1/stability and /v1/linear-model: a validated single-design request in, core.stability.analysis out.

The routers format the DesignAnalysis; what the request's fields mean for the analysis (a wheel or a damper
needs the gravity-gradient model; a wheel off the pitch axis is the wheel field's error) is said here once.
"""

from core.gyrostat.inputs import WheelNotAlongPitchError
from core.stability.analysis import DesignAnalysis, analyse_design

from .errors import RequestError


def analyse_request(req, moments, n_rad_s: float) -> DesignAnalysis:
    """core.stability.analysis.analyse_design of the request's design, wheel and damper; a wheel or a damper
    needs the gravity-gradient model (shared by /v1/stability and /v1/linear-model)."""
    wheel_or_damper = req.has_wheel_or_damper()
    if wheel_or_damper and req.model != "gravity_gradient":
        raise RequestError(f"a wheel or a damper needs model gravity_gradient, found {req.model}", field="model")
    try:
        return analyse_design(moments, n_rad_s, req.model, req.wheel_momentum_n_m_s if wheel_or_damper else None,
                              req.core_damper() if wheel_or_damper else None)
    except WheelNotAlongPitchError as exc:
        raise RequestError(str(exc), field="wheel_momentum_n_m_s") from None
