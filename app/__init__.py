"""gg-attitude web service: a thin FastAPI layer over the numerical core in ``core``.

The app converts units (km, deg, km^3/s^2 -> SI) in its schemas, calls core, and maps core
errors to HTTP in one table (``app.errors``). Build it with ``app.main.create_app()``.
"""

__version__ = "0.1.0"
