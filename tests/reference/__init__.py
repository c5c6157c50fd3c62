"""Reference models the tests (and benchmarks) check the service against: plain formulas, written apart from
the compiled kernels on purpose, and used by no part of the service (tests/test_architecture.py checks that
app/ and core/ never import them)."""
