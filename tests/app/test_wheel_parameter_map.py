"""What a pitch wheel does to the stable set of the Kx-Ky map (docs/stability.md, `wheel_parameter`).

The map's verdicts come from the gyrostat's closed-form conditions; each is checked here against
the eigenvalues of the state matrix that /v1/linear-model builds for a body with those K values
and that wheel, a second code path (the linearised equations of motion, not the conditions).
"""

import numpy as np
import pytest
from fastapi.testclient import TestClient

from app.main import create_app

IZ_KG_M2 = 100.0
ALTITUDE_KM = 500.0
GROWTH_TOL = 1e-6
"""An undamped gyrostat's stable roots are imaginary: a real part above 1e-6 n is growth, far above
the rounding of a 6x6 eigenproblem whose entries are of order n^2 (about 1e-16 n)."""

MAP_STABLE, MAP_UNSTABLE = 0, 2


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app()) as c:
        yield c


def inertia_for(kx: float, ky: float) -> list[float]:
    """Principal moments with Iz = IZ_KG_M2 and the given Kx = (Iz-Iy)/Ix, Ky = (Iz-Ix)/Iy."""
    iy = (1 - kx) / (1 - kx * ky)
    ix = 1 - ky * iy
    return [ix * IZ_KG_M2, iy * IZ_KG_M2, IZ_KG_M2]


def map_verdict(client, kx, ky, h_hat) -> int:
    r = client.post("/v1/stability-map", json={"points": [[kx, ky]], "wheel_parameter": h_hat})
    assert r.status_code == 200, r.text
    return r.json()["points"]["verdict"][0]


def grows_linearly(client, kx, ky, h_hat) -> bool:
    inertia = inertia_for(kx, ky)
    first = client.post("/v1/linear-model", json={"inertia_kg_m2": inertia, "orbit": {"altitude_km": ALTITUDE_KM}})
    n = first.json()["mean_motion_rad_s"]
    hz = h_hat * n * IZ_KG_M2
    r = client.post("/v1/linear-model", json={"inertia_kg_m2": inertia, "orbit": {"altitude_km": ALTITUDE_KM},
                                              "wheel_momentum_n_m_s": [0.0, 0.0, hz]})
    assert r.status_code == 200, r.text
    a = np.array(r.json()["state_matrix"], dtype=float)
    return bool(np.max(np.linalg.eigvals(a).real) > GROWTH_TOL * n)


# (kx, ky, h_hat, the map's verdict): the wheel moves the stable set; neither sign only widens it.
CASES = [
    (-0.99, -0.01, 0.0, MAP_STABLE),      # DeBra-Delp corner, rigid
    (-0.99, -0.01, 0.1, MAP_UNSTABLE),    # ... lost to a small positive wheel
    (-0.99, -0.36, 0.0, MAP_UNSTABLE),    # unstable as a rigid body
    (-0.99, -0.36, -5.0, MAP_STABLE),     # ... gained with a large negative wheel
    (0.5, 0.8, 0.5, MAP_STABLE),          # Lagrange, positive wheel
    (0.5, 0.8, -0.5, MAP_UNSTABLE),       # ... lost to a moderate negative wheel
]


@pytest.mark.parametrize(("kx", "ky", "h_hat", "verdict"), CASES)
def test_map_verdict_with_wheel_agrees_with_the_state_matrix(client, kx, ky, h_hat, verdict):
    assert map_verdict(client, kx, ky, h_hat) == verdict
    assert grows_linearly(client, kx, ky, h_hat) == (verdict == MAP_UNSTABLE)


def test_large_wheel_of_either_sign_stabilises_every_pitch_stable_point(client):
    """hz / (n Ix) and hz / (n Iy) large, of either sign: the wheel's gyroscopic stiffness dominates
    roll-yaw, so only pitch (Kz > 0) still decides. On this grid Iz / Ix >= 0.05, so |h_hat| = 1000
    makes |hz / (n Ix)| >= 50."""
    grid = np.linspace(-0.975, 0.975, 40)
    points = [[float(a), float(b)] for a in grid for b in grid]
    kx, ky = np.array(points).T
    pitch_stable = (ky - kx) / (1 - kx * ky) > 0
    for h_hat in (-1000.0, 1000.0):
        r = client.post("/v1/stability-map", json={"points": points, "wheel_parameter": h_hat})
        verdict = np.array(r.json()["points"]["verdict"])
        assert np.array_equal(verdict == MAP_STABLE, pitch_stable), h_hat
