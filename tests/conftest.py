"""Suite-wide test settings.

Hypothesis: no per-example deadline (the machines are shared and timing is not what these
tests check; speed is measured by benchmarks/), and derandomised in CI so a run is
repeatable (CI=true), while local runs keep exploring new examples.
"""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("default", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("ci", parent=settings.get_profile("default"), derandomize=True, print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") else "default")
