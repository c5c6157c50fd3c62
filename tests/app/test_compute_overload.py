"""The compute pool's overload, as a client sees it: 503 with Retry-After, at once."""

import time

from .conftest import make_client
from .test_plots_endpoints import SHORT


def test_a_full_compute_pool_answers_503_with_retry_after_over_http():
    with make_client(compute_threads=1, max_queued_jobs=0) as c:
        pool = c.app.state.compute
        token = object()
        c.portal.call(pool.limiter.acquire_on_behalf_of, token)  # the one worker is busy
        try:
            t0 = time.perf_counter()
            r = c.post("/v1/simulate", json=SHORT)
            took = time.perf_counter() - t0
        finally:
            c.portal.call(pool.limiter.release_on_behalf_of, token)
        assert r.status_code == 503 and r.headers["retry-after"] == "1"
        assert r.json()["detail"] == ("all 1 workers are busy and 0 requests are waiting (GG_MAX_QUEUED_JOBS = 0); "
                                      "retry later")
        assert took < 2.0  # refused at once, not after waiting (generous for a loaded machine)
        assert c.post("/v1/simulate", json=SHORT).status_code == 200  # served once the worker is free
