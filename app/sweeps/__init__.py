"""Sweeps as jobs: a spec is drawn into inputs once, cut into chunks, run on a backend (a local
process pool by default, or Dask), and its results kept in an SQLite store (app.sweeps.store).

Modules: tasks (the chunk function workers run), backends (where chunks run), runner (the job
lifecycle in a background thread), tables (the run table as CSV or NDJSON).
"""
