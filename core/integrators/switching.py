"""Switches of the right-hand side that the step loop holds over a step and turns at their roots (numba, nogil).

Two terms of the disturbed right-hand side (KIND_FULL, core.integrators.rhs) switch formula with the sign of a
smooth function g of the state: a hysteresis rod's slope with the sign of its dH/dtau (rising or falling branch,
core.integrators.magnetics_rhs), and an aerodynamic plate's projected area with the sign of its n.v (|n.v| for a
two-sided plate, max(0, n.v) for a one-sided one, v = A e2 the flow direction in body axes). Each switch makes a
kink of the right-hand side in time, and DOP853's error estimate rejects steps across a kink, often several times
over. So each switch holds a branch sigma in {+1, -1} over a step, with which the right-hand side uses that
branch's smooth formula (a rod's slope of the held branch; a plate's sigma (n.v), or n.v when wetted and 0 when
not), smooth inside the step; a step over a root of some g ends at the first root, located on the step's dense
output, and the branch turns there (core.integrators.loop): the model's switch exactly, without the kink.

The switches of a run are numbered rods first (j < n_rods, the rod's record in the magnetics block) and then the
plates (row j - n_rods of ``plates``). A switch is *against* its branch where g sigma < 0; an evaluation of the
right-hand side that finds one against its branch marks it seen (a root inside the step, even one whose g has the
same sign at both ends).
"""

import math

from numba import njit

from core.integrators.magnetics_rhs import (
    hold_rod_branches,
    rod_branch,
    rod_field_rates,
    rod_seen,
    set_rod_branch,
)
from core.integrators.rhs import N_EXT, PL_BRANCH, PL_NORMAL, PL_SEEN

REVERSAL_X_TOL = 1e-12
"""A switch's root is bracketed to 1e-12 of the step: over so short a time the held branch is the wrong one for at
most ~1e-15 rad, whose effect on a rod's B is of second order in it, and on a plate's area |g'| 1e-15, below the
rounding of the torque."""
REVERSAL_MAX_ITER = 60
"""Illinois iterations at most per root (it converges in ~10)."""
SHORTEN = -1.0
"""first_switch: a stage saw a switch against its branch that no probe finds (a root and back between the probes):
redo the step shorter."""
AT_START = -2.0
"""first_switch: a plate at its root (n.v = 0 exactly) at the step's start heads against its held branch: turn the
branch and redo the step."""


@njit(cache=True, nogil=True, error_model="numpy")
def dense_eval(x, y, F, out):
    """Interpolant at x = (t - t_old) / h in [0, 1] (scipy's Dop853DenseOutput, Horner form; F the
    loop's INTERPOLATOR_POWER rows)."""
    _dense_head(x, y, F, out, y.shape[0])


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _dense_head(x, y, F, out, n):
    """dense_eval's first n components (a plate's n.v needs the quaternion's 4 alone)."""
    rows = F.shape[0]
    for i in range(n):
        acc = 0.0
        for r in range(rows):
            acc += F[rows - 1 - r, i]
            acc *= x if r % 2 == 0 else 1.0 - x
        out[i] = y[i] + acc


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _flow_direction(y):
    """v = A e2 in body axes from q / |q|, the same arithmetic as the right-hand side's (rhs._disturbance_torque),
    so that a sign decided here is the sign the right-hand side sees."""
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    inv = 1.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    b1 = 2.0 * (q1 * q2 + q0 * q3) * inv
    b2 = (q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3) * inv
    b3 = 2.0 * (q2 * q3 - q0 * q1) * inv
    return b1, b2, b3


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _plate_cosine(plates, p, b1, b2, b3):
    return plates[p, PL_NORMAL] * b1 + plates[p, PL_NORMAL + 1] * b2 + plates[p, PL_NORMAL + 2] * b3


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def switch_values(tau, y, ext, plates, n_rods, out):
    """g of every switch at tau for the state y into out (n_rods + plates,): the rods' dH/dtau (A/m per rad),
    then the plates' n.v (dimensionless)."""
    if n_rods > 0:
        rod_field_rates(tau, y, ext, N_EXT, out)
    b1, b2, b3 = _flow_direction(y)
    for p in range(out.shape[0] - n_rods):
        out[n_rods + p] = _plate_cosine(plates, p, b1, b2, b3)


@njit(cache=True, nogil=True, error_model="numpy")
def hold_branches(y, ext, plates, n_rods, values):
    """Hold each switch's branch at the start of a run, from its g in values (switch_values at y).

    A rod: the sign of dH/dtau, rising at 0 (magnetics_rhs.hold_rod_branches). A plate: the sign of n.v; exactly
    edge-on (n.v = 0), the sign of its rate d(n.v)/dtau = n.(v x w_r), w_r = w - o the rate relative to LVLH
    (v is fixed in LVLH, so v' = -w_r x v; drag runs on circular orbits only, where LVLH turns at 1 in tau), the
    side it turns to; +1 (two-sided: |n.v|'s right branch; one-sided: wetted) where that is 0 too. A branch
    that still proves wrong (the plate leaves the edge-on position to the other side at higher order) is turned
    by the loop, which redoes the first step (first_switch's AT_START).
    """
    if n_rods > 0:
        hold_rod_branches(values[:n_rods], ext, N_EXT)
    b1, b2, b3 = _flow_direction(y)
    r1, r2, r3 = y[4], y[5], y[6]
    inv = 1.0 / (y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
    r1 -= 2.0 * (y[1] * y[3] - y[0] * y[2]) * inv
    r2 -= 2.0 * (y[2] * y[3] + y[0] * y[1]) * inv
    r3 -= (y[0] * y[0] - y[1] * y[1] - y[2] * y[2] + y[3] * y[3]) * inv
    d1, d2, d3 = b2 * r3 - b3 * r2, b3 * r1 - b1 * r3, b1 * r2 - b2 * r1
    for p in range(values.shape[0] - n_rods):
        g = values[n_rods + p]
        if g == 0.0:
            g = _plate_cosine(plates, p, d1, d2, d3)
        plates[p, PL_BRANCH] = -1.0 if g < 0.0 else 1.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def switch_branch(ext, plates, n_rods, j):
    """The branch held for switch j (+1.0 or -1.0)."""
    if j < n_rods:
        return rod_branch(ext, N_EXT, j)
    return plates[j - n_rods, PL_BRANCH]


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def set_switch_branch(ext, plates, n_rods, j, branch):
    """Hold branch (+1.0 or -1.0) for switch j."""
    if j < n_rods:
        set_rod_branch(ext, N_EXT, j, branch)
    else:
        plates[j - n_rods, PL_BRANCH] = branch


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def clear_seen(ext, plates, n_rods, n_switches):
    """Clear every switch's seen mark (before a step attempt)."""
    for r in range(n_rods):
        rod_seen(ext, N_EXT, r, True)
    for p in range(n_switches - n_rods):
        plates[p, PL_SEEN] = 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def switches_turned(tau, y, ext, plates, n_rods, values, seen):
    """After a step attempt ending at (tau, y): every switch's g into values (switch_values), its seen mark into
    seen; whether any switch was seen or ends against its branch (a root in the step)."""
    switch_values(tau, y, ext, plates, n_rods, values)
    turned = False
    for r in range(n_rods):
        seen[r] = rod_seen(ext, N_EXT, r, False)
        turned = turned or seen[r] or values[r] * rod_branch(ext, N_EXT, r) < 0.0
    for p in range(values.shape[0] - n_rods):
        j = n_rods + p
        seen[j] = plates[p, PL_SEEN] != 0.0
        turned = turned or seen[j] or values[j] * plates[p, PL_BRANCH] < 0.0
    return turned


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _switch_on_step(j, x, t, h, y, F, ext, plates, n_rods, ystage, work):
    """Switch j's g at x along the step's dense output."""
    if j < n_rods:
        dense_eval(x, y, F, ystage)
        rod_field_rates(t + x * h, ystage, ext, N_EXT, work)
        return work[j]
    _dense_head(x, y, F, ystage, 4)
    b1, b2, b3 = _flow_direction(ystage)
    return _plate_cosine(plates, j - n_rods, b1, b2, b3)


@njit(cache=True, nogil=True, error_model="numpy")
def first_switch(t, h, y, F, ext, plates, n_rods, g0, g1, seen, ystage, work, nodes):
    """(x, j): x in (0, 1] of the step's first root of a switch against its held branch (1.0: none bracketed).

    g0 and g1 are the switches' g at the step's ends (switch_values); seen[j] that an evaluation saw switch j
    against its branch. For such a switch, or one whose g at the end is against its branch, the dense output is
    probed at ``nodes`` (increasing abscissae in [0, 1] ending at 1.0: loop.REVERSAL_NODES) for the first g
    against the branch (so that the first of several roots in the step is found, or a root and back); the root
    in that bracket is found by the Illinois method along the dense output, and the end of its final bracket,
    past the root, where g has its new sign, is returned. x is SHORTEN
    when a stage saw a switch against its branch that no probe finds, for the caller to redo the step shorter, and
    AT_START when plate switch j, exactly at its root at the start, is against its branch at the first probe, for
    the caller to turn its branch and redo the step; j is that switch (-1 otherwise).
    """
    x_first = 1.0
    rod_first = True  # x_first is a rod's (or the step's end)
    for j in range(g1.shape[0]):
        branch = switch_branch(ext, plates, n_rods, j)
        if not (seen[j] or g1[j] * branch < 0.0):
            continue
        # the first probe against the branch brackets the first root with the probe before it
        a, ga, b, gb = 0.0, g0[j], 1.0, 0.0
        for i in range(nodes.shape[0]):
            x = nodes[i]
            if x <= 0.0:
                continue
            if x > x_first:
                # x_first itself is the last probe, lest a root between the node before it and it be missed; a rod
                # after a rod's root probes the nodes alone (so the rods' runs stay as they were)
                if j < n_rods and rod_first:
                    break
                x = x_first
            g = g1[j] if x == 1.0 else _switch_on_step(j, x, t, h, y, F, ext, plates, n_rods, ystage, work)
            if g * branch < 0.0:
                b, gb = x, g
                break
            a, ga = x, g
            if x == x_first:
                break
        if gb == 0.0 and x_first == 1.0 and seen[j]:  # a stage saw it, no probe did: the caller shortens the step
            return SHORTEN, j
        if gb == 0.0 or ga * branch < 0.0:  # none against the branch before x_first (or at the start itself)
            continue
        if j >= n_rods and a == 0.0 and ga == 0.0:  # an edge-on plate that leaves to the other side
            return AT_START, j
        side = 0
        for _ in range(REVERSAL_MAX_ITER):
            if b - a <= REVERSAL_X_TOL or ga == 0.0:
                break
            x = (a * gb - b * ga) / (gb - ga)
            if not (a < x < b):
                x = 0.5 * (a + b)
            g = _switch_on_step(j, x, t, h, y, F, ext, plates, n_rods, ystage, work)
            if g == 0.0:
                b = x
                break
            if (g > 0.0) == (gb > 0.0):
                b, gb = x, g
                if side == -1:
                    ga *= 0.5
                side = -1
            else:
                a, ga = x, g
                if side == 1:
                    gb *= 0.5
                side = 1
        if b < x_first:
            x_first = b
            rod_first = j < n_rods
    return x_first, -1


@njit(cache=True, nogil=True, error_model="numpy")
def turn_branches(ext, plates, n_rods, values):
    """After a step, hold each switch's branch at the sign of its g in values (at the step's end); a g that is
    exactly 0 is a switch at its root (found to the last bit): it heads for the other branch."""
    for j in range(values.shape[0]):
        old = switch_branch(ext, plates, n_rods, j)
        set_switch_branch(ext, plates, n_rods, j, -old if values[j] == 0.0 else math.copysign(1.0, values[j]))
