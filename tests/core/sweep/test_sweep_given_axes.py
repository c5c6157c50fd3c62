"""core.sweep.runs.run_chunk with body_axes given: each run turns its given-axes inputs into its own tensor's principal
axes, so it equals the principal-axes run of the inputs turned by hand (and differs from the unturned one)."""

import math

import numpy as np
import pytest

from core.attitude.frames import dcm_from_quaternion
from core.body.body_axes import rates_to_principal, vectors_to_principal
from core.body.inertia import principal_axes
from core.disturbances import models as dist
from core.errors import InputError
from core.gyrostat.model import rate_damper
from core.orbit import circular_orbit
from core.sweep.runs import COL, run_chunk, tensor_from_terms

ORBIT = circular_orbit(altitude_m=500e3)
TURN = dcm_from_quaternion(np.array([0.9, 0.25, -0.3, 0.2]))
THRESHOLD = math.radians(10)
DURATION = 2 * ORBIT.period_s
SAME_RUN = 1e-12
"""Runs that differ only by the rounding of the turned isotropic damper (1 +- 1e-16): the metrics agree to ~1e-15."""


def tensor_terms(moments, turn):
    j = turn.T @ np.diag(moments) @ turn
    return [j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[0, 2], j[1, 2]]


ROWS = np.array([
    tensor_terms([100.0, 200.0, 250.0], TURN) + [0.05, -0.02, 0.03, 1e-4, -2e-4, 5e-5] + [0.0, 0.0, 0.01, 0.3],
    tensor_terms([110.0, 190.0, 260.0], TURN) + [-0.04, 0.06, 0.0, 0.0, 1e-4, 0.0] + [0.001, -0.002, 0.02, 0.5],
])
SOURCES = (dist.constant_torque([2e-6, -1e-6, 3e-6]),
           dist.magnetic_dipole_torque([0.5, -1.0, 2.0], inclination_rad=1.0))
DAMPER = rate_damper([1.0, 1.0, 1.0])  # isotropic: diagonal about any axes


def by_hand(row):
    """The row with its angles, rates and wheel turned into the row's principal axes, and those axes' D."""
    d = principal_axes(tensor_from_terms(row[:6])).dcm_body_from_given
    alpha, rates = rates_to_principal(row[6:9], row[9:12], d)
    return np.concatenate([row[:6], alpha, rates, vectors_to_principal(row[12:15], d), row[15:]]), d


def run(rows, disturbances, body_axes):
    return run_chunk(rows, ORBIT, DURATION, 201, THRESHOLD, layout="tensor", gyrostat=True, damper=DAMPER,
                     disturbances=disturbances, body_axes=body_axes).values


def test_each_run_turns_its_inputs_into_its_own_principal_axes():
    given = run(ROWS, SOURCES, "given")
    for i, row in enumerate(ROWS):
        turned, d = by_hand(row)
        expected = run(turned[None, :], tuple(dist.in_principal_axes(s, d) for s in SOURCES), "principal")[0]
        # the same computation but for the damper: D diag(1, 1, 1) D^T is the identity to rounding
        np.testing.assert_allclose(given[i], expected, rtol=SAME_RUN, atol=0)
    # and the check can fail: the given-axes inputs read as principal ones are another run
    unturned = run(ROWS, SOURCES, "principal")
    assert not np.allclose(unturned[:, COL["max_abs_alpha_x_rad"]], given[:, COL["max_abs_alpha_x_rad"]],
                           rtol=1e-6)


def test_an_anisotropic_rate_damper_off_the_principal_axes_is_a_run_error():
    r = run_chunk(ROWS, ORBIT, DURATION, 51, THRESHOLD, layout="tensor", gyrostat=True,
                  damper=rate_damper([0.1, 0.2, 0.3]), body_axes="given")
    assert [i for i, _ in r.errors] == [0, 1]
    assert all("must be diagonal about the principal axes too" in msg for _, msg in r.errors)


def test_body_axes_must_be_named():
    with pytest.raises(InputError, match="body_axes must be 'principal' or 'given', found 'structure'"):
        run_chunk(ROWS, ORBIT, DURATION, 51, THRESHOLD, layout="tensor", gyrostat=True, body_axes="structure")
