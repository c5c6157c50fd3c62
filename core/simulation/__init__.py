"""Time histories.

nonlinear: the compiled nonlinear simulator; linear: the exact linear solution; inputs: checks, defaults,
sample times, initial state; results: the frozen result objects; batch: many runs over the cores.
"""
