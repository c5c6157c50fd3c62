"""core.design.pareto: domination, the non-dominated set and the hypervolume against brute force."""

import itertools

import numpy as np

from core.design import dominates, hypervolume, non_dominated


def brute_non_dominated(f):
    return np.array([not any(dominates(g, x) for g in f) for x in f])


def test_non_dominated_is_the_brute_force_set():
    rng = np.random.default_rng(7)
    for d in (1, 2, 3):
        f = rng.integers(0, 6, (40, d)).astype(float)  # small integers: ties and equal points
        assert non_dominated(f).tolist() == brute_non_dominated(f).tolist()


def test_hypervolume_of_boxes():
    assert hypervolume([[1.0, 2.0]], [3.0, 3.0]) == 2.0
    # two steps: [0,1]x[2,3] u [1,3]x[1,3] -> 1 + 4
    assert hypervolume([[0.0, 2.0], [1.0, 1.0], [2.0, 2.5]], [3.0, 3.0]) == 5.0
    assert hypervolume([[4.0, 0.0]], [3.0, 3.0]) == 0.0  # beyond the reference: nothing


def test_hypervolume_in_three_objectives_is_the_union_of_boxes():
    rng = np.random.default_rng(11)
    f = rng.integers(0, 4, (8, 3)).astype(float)
    r = np.full(3, 4.0)
    # count the unit cells of [0, 4)^3 that some point dominates (integer corners: the union exactly)
    cells = sum(1 for c in itertools.product(range(4), repeat=3) if np.any(np.all(f <= np.array(c), axis=1)))
    assert hypervolume(f, r) == float(cells)


