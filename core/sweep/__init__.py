"""Sweeps: many nonlinear runs from drawn inputs.

inputs: distributions and their reproducible draws; runs: the runs, their metrics and the summary;
statistics: proportions with confidence intervals, percentiles.
"""
