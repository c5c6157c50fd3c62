"""One router per resource; each route converts nothing itself beyond calling schema helpers."""
