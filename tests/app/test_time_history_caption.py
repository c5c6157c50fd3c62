"""The time-history picture names its design and its orbit."""

import re

from app.pictures.time_history import design_caption
from core.orbit import circular_orbit, eccentric_orbit

from .test_plots_endpoints import HISTORY, SHORT


def text_of(svg: bytes) -> str:
    """The text drawn in a matplotlib SVG (glyphs are paths; each text is kept in a comment)."""
    return " ".join(re.findall(r"<!-- (.*?) -->", svg.decode()))


def test_the_caption_names_the_moments_k_and_the_orbit():
    assert design_caption([100.0, 200.0, 250.0], circular_orbit(altitude_m=500e3)) == (
        "design: Ix, Iy, Iz = 100, 200, 250 kg m$^2$ (Kx 0.5, Ky 0.75)\n"
        "orbit: 500 km circular about Earth, period 94.62 min")
    ecc = eccentric_orbit(eccentricity=0.1, perigee_altitude_m=500e3, true_anomaly0_rad=0.0,
                          mu_m3_s2=4902.800066e9, body_radius_m=1737.4e3)
    assert design_caption([100.0, 200.0, 250.0], ecc).endswith("orbit: e = 0.1, perigee 500 km about Moon, period "
                                                               f"{ecc.period_s / 60:.4g} min")
    odd = circular_orbit(altitude_m=500e3, mu_m3_s2=1e14, body_radius_m=1e6)
    assert "about mu 100000 km^3/s^2, radius 1000 km" in design_caption([100.0, 200.0, 250.0], odd)


def test_the_endpoints_picture_carries_the_caption(client):
    r = client.post(HISTORY, json={**SHORT, "orbit": {"altitude_km": 100.0, "body": "moon"}})
    assert r.status_code == 200
    text = text_of(r.content)
    assert "design: Ix, Iy, Iz = 100, 200, 250 kg m$^2$ (Kx 0.5, Ky 0.75)" in text
    assert "orbit: 100 km circular about Moon" in text
