"""The Kz x e chart's Python side (core.eccentric.chart): its default grid, the monodromy trace that draws the
stability edges."""

import numpy as np

from core.eccentric import chart as ec


def test_default_kz_tiles_the_pitch_stable_part():
    kz = ec.default_kz()
    edges = np.unique(np.concatenate([np.linspace(a, b, n + 1) for a, b, n in ec.DEFAULT_KZ_CELLS]))
    assert edges[0] == 0.0 and edges[-1] == 1.0 and kz.size == edges.size - 1 == 41
    assert np.all((kz > edges[:-1]) & (kz < edges[1:]))  # one column inside each cell: Kz > 0 throughout


def test_trace_says_what_the_multipliers_say():
    """det M = 1: |tr M| < 2 exactly when both pitch multipliers are on the unit circle (away from the edge,
    where |tr M| - 2 is of order MULTIPLIER_TOL^2 and either verdict is right)."""
    c = ec.stability_chart(np.linspace(0.02, 0.3, 15), [0.0, 0.05, 0.1])
    gap = np.abs(c.trace_pitch) - 2.0
    clear = c.found & (np.abs(gap) > 1e-9)
    assert np.array_equal((gap < 0.0)[clear], c.stable_pitch[clear])
    assert np.all(np.isnan(c.trace_pitch[~c.found]))
    assert (gap[clear] > 0.0).any() and (gap[clear] < 0.0).any()  # the tongue at Kz = 1/12 is in the grid
