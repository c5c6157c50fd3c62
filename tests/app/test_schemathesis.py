"""Schemathesis against the committed OpenAPI spec and a real uvicorn server.

Every operation of openapi/openapi.json gets a seeded, bounded number of generated requests
(valid ones and ones that break the schema); every response must be no 5xx and conform to the
spec (status code documented, content type, body schema, headers). The server runs with small
limits so that generated requests stay cheap, and its limits are part of what gets exercised.
"""

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, seed, settings

from app.openapi import SPEC_PATH

from .server_process import uvicorn_server

pytestmark = [pytest.mark.server, pytest.mark.slow]

EXAMPLES_PER_OPERATION = 30

schema = schemathesis.openapi.from_path(SPEC_PATH)
# Bounded: the explicit examples of the spec plus EXAMPLES_PER_OPERATION generated cases per mode (valid,
# schema-violating). The coverage phase (every boundary of every field, ~1000 cases per operation) is off:
# it alone took minutes; the hostile-payload table of test_bad_payloads.py covers boundaries by hand.
schema.config.phases.coverage.enabled = False
checks = schema.config.checks
# A schema-violating request may also be refused for its size (a generated array far over maxItems).
checks.negative_data_rejection.expected_statuses = [*checks.negative_data_rejection.expected_statuses, "413"]
# A schema-valid request may still be refused with 422 for what a JSON schema cannot say (the triangle
# inequality of the moments, an orbit inside its body, a GG_ limit of this server) or 413 for its size.
# 404 for an id that is well formed but names nothing (a sweep that does not exist).
checks.positive_data_acceptance.expected_statuses = ["2xx", "404", "413", "422"]


@pytest.fixture(scope="module")
def api(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("schemathesis")
    with uvicorn_server(
        tmp,
        max_samples=2001, max_orbits=50, max_map_points=5000, max_point_masses=50, max_integrator_steps=200_000,
        compute_threads=2, max_queued_jobs=64, compute_timeout_s=60,
        sweeps_db_path=tmp / "sweeps.sqlite3", max_sweep_runs=64, max_queued_sweeps=10_000, sweep_workers=0,
    ) as server:
        yield server
        # the server is still healthy after the whole run
        assert httpx.get(server.base + "/healthz", timeout=5).status_code == 200
        assert "Traceback" not in server.log(), server.log()[-5000:]


@schema.parametrize()
@seed(20261213)
@settings(max_examples=EXAMPLES_PER_OPERATION, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
def test_every_response_conforms_to_the_spec(case, api):
    case.call_and_validate(base_url=api.base, timeout=60)
