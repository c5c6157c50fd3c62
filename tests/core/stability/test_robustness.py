"""The robustness report (core.stability.robustness): all analyses of one design at once."""

import pytest

from core.body.inertia import k_parameters
from core.errors import InputError
from core.orbit import circular_orbit
from core.stability.classification import classify
from core.stability.robustness import robustness

ORBIT = circular_orbit(altitude_m=500e3)


def test_report_combines_the_parts_and_notes_a_missing_pitch():
    rep = robustness([200.0, 100.0, 250.0], ORBIT, orbits=1.0, angle_tol_rad=1e-2)
    assert rep.pitch is None and "Kz" in rep.pitch_note
    assert rep.roll_yaw is None and "not applicable" in rep.roll_yaw_note
    assert rep.margins.verdict == rep.inertia.verdict == "unstable"
    assert len(rep.bounded.axes) == 4
    assert rep.stability == classify(*(float(v) for v in k_parameters(200.0, 100.0, 250.0)))
    assert robustness([100.0, 200.0, 250.0], simulate=False).bounded is None
    with pytest.raises(InputError, match="need an orbit"):
        robustness([100.0, 200.0, 250.0])


def test_report_searches_only_the_axes_asked_for():
    rep = robustness([200.0, 100.0, 250.0], ORBIT, orbits=0.5, angle_tol_rad=0.1, axes=["z"])
    assert [a.axis for a in rep.bounded.axes] == ["z"]
    with pytest.raises(InputError, match="axis must be one of x, y, z, combined; found 'w'"):
        robustness([200.0, 100.0, 250.0], ORBIT, orbits=0.5, axes=["w"])
