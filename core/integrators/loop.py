"""The one adaptive DOP853 step loop (numba, nogil), compiled once per right-hand side.

Dormand-Prince 8(5,3): the step, error norm, step-size control and initial step follow scipy's DOP853
(scipy/integrate/_ivp/rk.py, common.py; Hairer, Norsett and Wanner, "Solving ODEs I", Sec. II.4 and II.10),
so a tolerance means what it means there. Sample times are filled from the 7th-order continuous extension
(3 extra stages per step that holds a sample; scipy's Dop853DenseOutput), never by linear interpolation, so
the number of samples does not limit the step size. Trouble is a status code; max_steps and a deadline bound
the work.

The right-hand sides (KIND_*): the simulator's three (core.integrators.rhs: after each accepted step |q| is
projected back to 1, samples are stored or folded into the running metrics) and the eccentric pitch
libration's (core.integrators.rhs_pitch, KIND_PITCH: integrated from tau[0] to tau[1] with no samples
between, and its own step policy, kept so its results stay what they were: a first step of
min(PITCH_FIRST_STEP, span), landing exactly on the end, a step counted collapsed when under
10 eps max(|t|, 1) with more than that left, no cap on the growth after a rejection, no finiteness test of
the state; and the largest |alpha| over the steps, refined where alpha' changes sign).
_specialised_integrator compiles one copy of the loop per kind, each calling its right-hand side directly.
A disturbed run's switches (hysteresis rods' branches, aerodynamic plates' sides: core.integrators.switching)
are held over each step, and a step over a root of one ends at the root, on the dense output.
"""

import math

import numpy as np
from numba import njit

from core.integrators.clock import CHECK_MASK, monotonic_s
from core.integrators.dop853_tableau import E3, E5, INTERPOLATOR_POWER, N_STAGES, N_STAGES_EXTENDED, A, B, C, D
from core.integrators.magnetics_rhs import rod_count
from core.integrators.metrics import update_metrics
from core.integrators.rhs import (
    KIND_FULL,
    KIND_GYROSTAT,
    KIND_PLAIN,
    KINDS,
    N_EXT,
    rhs,
    rhs_disturbed,
    rhs_gyrostat,
    rhs_kind,
)
from core.integrators.rhs_pitch import pitch_rhs
from core.integrators.switching import (
    AT_START,
    clear_seen,
    dense_eval,
    first_switch,
    hold_branches,
    set_switch_branch,
    switch_branch,
    switch_values,
    switches_turned,
    turn_branches,
)

REVERSAL_NODES = np.unique(np.concatenate((C[1:N_STAGES_EXTENDED], np.linspace(0.0, 1.0, 9))))
"""Abscissae in [0, 1] where the dense output is probed for a switch's root inside a step whose ends agree
(switching.first_switch): the stages' nodes (one of them saw it) and eighths."""

KIND_PITCH = 3
"""The eccentric pitch libration (rhs_pitch.pitch_rhs)."""

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
"""Step-size controller of scipy's RungeKutta: h_new = h * clip(SAFETY err^(-1/8), 0.2, 10)."""
ERROR_EXPONENT = -1.0 / 8.0
"""-1 / (q + 1) with q = 7, the order of DOP853's error estimator."""
MIN_STEP_ULPS = 10.0
"""A step shorter than 10 eps max(|tau|, 1), about scipy's 10 ulp of tau, counts as collapsed."""
EPS = float(np.finfo(float).eps)
PITCH_FIRST_STEP = 0.05
"""First step of a pitch integration (rad of true anomaly)."""

STATUS_DONE = 0
STATUS_MAX_STEPS = 1
STATUS_STEP_COLLAPSE = 2
STATUS_NON_FINITE = 3
STATUS_WALL_TIME = 4

Q_SLICE = 4
"""The first Q_SLICE state components are the quaternion."""

@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def rhs_of(kind, tau, y, params, ext, terms, plates, dy):
    """Call the right-hand side of ``kind`` (KIND_*). For the calls made once per run or per
    sampled step; the stage loop of _specialised_integrator spells the branches out."""
    if kind == KIND_PLAIN:
        rhs(tau, y, params, dy)
    elif kind == KIND_GYROSTAT:
        rhs_gyrostat(tau, y, params, ext, dy)
    elif kind == KIND_PITCH:
        pitch_rhs(int(ext[0]), params, tau, y, dy, terms)
    else:  # KIND_FULL: rhs_full of a run with disturbances (rhs_kind)
        rhs_disturbed(tau, y, params, ext, terms, plates, dy)


@njit(cache=True, nogil=True, error_model="numpy")
def _all_finite(v):
    for i in range(v.shape[0]):
        if not math.isfinite(v[i]):
            return False
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _rms_scaled(v, scale):
    s = 0.0
    for i in range(v.shape[0]):
        r = v[i] / scale[i]
        s += r * r
    return math.sqrt(s / v.shape[0])


@njit(cache=True, nogil=True, error_model="numpy")
def _initial_step(kind, params, ext, terms, plates, t0, y0, f0, t_bound, rtol, atol, y1, f1, scale):
    """Hairer's starting step (scipy.integrate._ivp.common.select_initial_step), order 7."""
    n = y0.shape[0]
    interval = abs(t_bound - t0)
    for i in range(n):
        scale[i] = atol + abs(y0[i]) * rtol
    d0 = _rms_scaled(y0, scale)
    d1 = _rms_scaled(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    for i in range(n):
        y1[i] = y0[i] + h0 * f0[i]
    rhs_of(kind, t0 + h0, y1, params, ext, terms, plates, f1)
    for i in range(n):
        y1[i] = f1[i] - f0[i]
    d2 = _rms_scaled(y1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, interval)


@njit(cache=True, nogil=True, error_model="numpy")
def _combine(coef, K, stages, out):
    """out = sum_{j < stages} coef[j] K[j]."""
    n = out.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(stages):
            acc += coef[j] * K[j, i]
        out[i] = acc


@njit(cache=True, nogil=True, error_model="numpy")
def _stage_state(y, h, K, s, ystage):
    """ystage = y + h sum_{j<s} A[s, j] K[j]."""
    n = y.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(s):
            acc += A[s, j] * K[j, i]
        ystage[i] = y[i] + h * acc


@njit(cache=True, nogil=True, error_model="numpy")
def _dense_coefficients(kind, t, h, y, y_new, K, ystage, F, params, ext, terms, plates):
    """Extra stages 13-15 and the 7 interpolant rows F (scipy's DOP853._dense_output_impl)."""
    n = y.shape[0]
    for s in range(N_STAGES + 1, N_STAGES_EXTENDED):
        _stage_state(y, h, K, s, ystage)
        rhs_of(kind, t + C[s] * h, ystage, params, ext, terms, plates, K[s])
    for i in range(n):
        dy = y_new[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[N_STAGES, i] + K[0, i])
    for r in range(INTERPOLATOR_POWER - 3):
        _combine(D[r], K, N_STAGES_EXTENDED, F[3 + r])
        for i in range(n):
            F[3 + r, i] *= h


@njit(cache=True, nogil=True, error_model="numpy")
def _emit(k, tau_k, yk, params, ext, store, y_out, metrics):
    if store:
        for i in range(yk.shape[0]):
            y_out[k, i] = yk[i]
    else:
        update_metrics(k, tau_k, yk, params, ext, metrics)


@njit(cache=True, nogil=True, error_model="numpy")
def _pitch_step(p, t, y, f, h, K, ystage, y_new, a):
    """One DOP853 step of the pitch alone (rows 0) of size h from (t, y), f = f(t, y); fills y_new, K."""
    n = y.shape[0]
    for i in range(n):
        K[0, i] = f[i]
    for s in range(1, N_STAGES):
        _stage_state(y, h, K, s, ystage)
        pitch_rhs(0, p, t + C[s] * h, ystage, K[s], a)
    _combine(B, K, N_STAGES, y_new)
    for i in range(n):
        y_new[i] = y[i] + h * y_new[i]
    pitch_rhs(0, p, t + h, y_new, K[N_STAGES], a)


@njit(cache=True, nogil=True, error_model="numpy")
def _peak_between(p, t, y, h, peak):
    """Largest |alpha| where alpha' = 0 inside the step (t, t + h): Newton on alpha'(t + x)."""
    y2 = y[:2].copy()
    f2 = np.empty(2)
    K = np.empty((N_STAGES + 1, 2))
    ys = np.empty(2)
    yn = np.empty(2)
    a = np.empty((6, 6))
    pitch_rhs(0, p, t, y2, f2, a)
    x = 0.5 * h
    for _ in range(8):
        _pitch_step(p, t, y2, f2, x, K, ys, yn, a)
        acc = K[N_STAGES, 1]
        if acc == 0.0:
            break
        dx = -yn[1] / acc
        x = min(max(x + dx, 0.0), h)
        if abs(dx) < 1e-15 * max(1.0, abs(t)):
            break
    _pitch_step(p, t, y2, f2, x, K, ys, yn, a)
    return max(peak, abs(yn[0]))


def _specialised_integrator(kind):
    """The integrator (see integrate) compiled for the right-hand side ``kind`` (KIND_*) alone.

    ``kind`` is a constant of the closure, so numba prunes the branches on it and each
    right-hand side gets a stage loop of its own, calling it directly: the one loop that read
    every coefficient from ext and branched on its flags made a wheel's step 2.3x the rigid
    body's, for ~15 more flops per evaluation (benchmarks/RESULTS.md, per-step cost). numba's cache
    keeps the copies apart and reuses them across processes: its index key hashes the closure's
    cell, an int (a dispatcher there would carry a per-process uuid into the key, so the cache
    would never hit; tests/core/integrators/test_integrator_specialised.py checks this).
    """
    @njit(cache=True, nogil=True, error_model="numpy")
    def integrate_kind(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms, plates):
        """integrate (below), for the right-hand side ``kind`` only."""
        n = y0.shape[0]
        n_samples = tau.shape[0]
        K = np.empty((N_STAGES_EXTENDED, n))
        F = np.empty((INTERPOLATOR_POWER, n))
        y = y0.copy()
        y_new = np.empty(n)
        ystage = np.empty(n)
        yk = np.empty(n)
        scale = np.empty(n)
        err5 = np.empty(n)
        err3 = np.empty(n)
        f = np.empty(n)
        rows = int(ext[0]) if kind == KIND_PITCH else 0
        t = tau[0]
        t_bound = tau[n_samples - 1]
        # switches (core.integrators.switching): each hysteresis rod's branch and each aerodynamic plate's side is
        # held over a step, in this run's own copies of ext and plates, and a step over a root of a rod's dH/dtau
        # or of a plate's n.v ends at the root
        n_rods = rod_count(ext, N_EXT) if kind == KIND_FULL else 0
        n_switches = n_rods + plates.shape[0] if kind == KIND_FULL else 0
        rates0 = np.empty(n_switches)
        rates = np.empty(n_switches)
        work = np.empty(n_rods)
        seen = np.zeros(n_switches, dtype=np.bool_)
        if kind == KIND_FULL and n_switches > 0:
            if n_rods > 0:
                ext = ext.copy()
            if n_switches > n_rods:
                plates = plates.copy()
            switch_values(t, y, ext, plates, n_rods, rates0)
            hold_branches(y, ext, plates, n_rods, rates0)
        rhs_of(kind, t, y, params, ext, terms, plates, f)
        nfev = 1
        steps = 0
        rejected = 0
        norm_defect = 0.0
        peak = abs(y[0])
        _emit(0, tau[0], y, params, ext, store, y_out, metrics)
        k = 1
        if not (_all_finite(y) and _all_finite(f)):
            return STATUS_NON_FINITE, k, nfev, steps, rejected, norm_defect, t
        if kind == KIND_PITCH:
            h_abs = min(PITCH_FIRST_STEP, t_bound - t)
        else:
            h_abs = _initial_step(kind, params, ext, terms, plates, t, y, f, t_bound, rtol, atol, ystage, yk, scale)
            nfev += 1
        if not (h_abs > 0.0 and math.isfinite(h_abs)):  # scaled norms overflowed (absurd tolerance)
            h_abs = 0.0
        status = STATUS_DONE
        while k < n_samples:
            min_step = MIN_STEP_ULPS * EPS * max(abs(t), 1.0)
            if h_abs < min_step and kind != KIND_PITCH:
                h_abs = min_step
            accepted = False
            was_rejected = False
            finite = True
            dense_ready = False
            while not accepted:
                if steps + rejected >= max_steps:
                    status = STATUS_MAX_STEPS
                    break
                if (steps + rejected) & CHECK_MASK == 0 and monotonic_s() > deadline:
                    status = STATUS_WALL_TIME
                    break
                if kind == KIND_PITCH:
                    remaining = t_bound - t
                    if h_abs < MIN_STEP_ULPS * EPS * max(abs(t), 1.0) < remaining:
                        status = STATUS_STEP_COLLAPSE
                        break
                    h = min(remaining, h_abs)
                    t_new = t_bound if h == remaining else t + h
                    t_end = t + h
                else:
                    if not h_abs >= min_step:
                        status = STATUS_STEP_COLLAPSE if finite else STATUS_NON_FINITE
                        break
                    t_new = t + h_abs
                    if t_new > t_bound:
                        t_new = t_bound
                    h = t_new - t
                    t_end = t_new
                h_abs = h
                if kind == KIND_FULL and n_switches > 0:
                    clear_seen(ext, plates, n_rods, n_switches)
                for i in range(n):
                    K[0, i] = f[i]
                # the two hot calls spell out the choice of right-hand side: the same branches
                # in the inlined rhs_of made every step ~40% dearer (benchmarks/RESULTS.md, per-step cost)
                for s in range(1, N_STAGES):
                    _stage_state(y, h, K, s, ystage)
                    if kind == KIND_PLAIN:
                        rhs(t + C[s] * h, ystage, params, K[s])
                    elif kind == KIND_GYROSTAT:
                        rhs_gyrostat(t + C[s] * h, ystage, params, ext, K[s])
                    elif kind == KIND_PITCH:
                        pitch_rhs(rows, params, t + C[s] * h, ystage, K[s], terms)
                    else:
                        rhs_disturbed(t + C[s] * h, ystage, params, ext, terms, plates, K[s])
                _combine(B, K, N_STAGES, y_new)
                for i in range(n):
                    y_new[i] = y[i] + h * y_new[i]
                if kind == KIND_PLAIN:
                    rhs(t_end, y_new, params, K[N_STAGES])
                elif kind == KIND_GYROSTAT:
                    rhs_gyrostat(t_end, y_new, params, ext, K[N_STAGES])
                elif kind == KIND_PITCH:
                    pitch_rhs(rows, params, t_end, y_new, K[N_STAGES], terms)
                else:
                    rhs_disturbed(t_end, y_new, params, ext, terms, plates, K[N_STAGES])
                nfev += N_STAGES
                # scipy DOP853._estimate_error_norm: h |e5|^2 / sqrt((|e5|^2 + 0.01 |e3|^2) n)
                _combine(E5, K, N_STAGES + 1, err5)
                _combine(E3, K, N_STAGES + 1, err3)
                e5 = 0.0
                e3 = 0.0
                for i in range(n):
                    sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    e5 += (err5[i] / sc) ** 2
                    e3 += (err3[i] / sc) ** 2
                if e5 == 0.0 and e3 == 0.0:
                    err = 0.0
                else:
                    err = h * e5 / math.sqrt((e5 + 0.01 * e3) * n)
                finite = kind == KIND_PITCH or _all_finite(y_new)
                if not math.isfinite(err):  # overflow of the scaled error: reject as hard as allowed
                    err = math.inf
                if finite and err < 1.0:
                    factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
                    if was_rejected and kind != KIND_PITCH:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    accepted = True
                    if kind == KIND_FULL and n_switches > 0:
                        if switches_turned(t_new, y_new, ext, plates, n_rods, rates, seen):
                            _dense_coefficients(kind, t, h, y, y_new, K, ystage, F, params, ext, terms, plates)
                            nfev += N_STAGES_EXTENDED - N_STAGES - 1
                            dense_ready = True
                            x, j = first_switch(t, h, y, F, ext, plates, n_rods, rates0, rates, seen, ystage, work,
                                                REVERSAL_NODES)
                            if x < 0.0:  # redo the step: at half its size (a root seen at a stage, not bracketed by
                                accepted = False  # a probe), or as long with an edge-on plate's branch turned
                                dense_ready = False
                                was_rejected = True
                                rejected += 1
                                if x == AT_START:
                                    set_switch_branch(ext, plates, n_rods, j, -switch_branch(ext, plates, n_rods, j))
                                    h_abs = h
                                else:
                                    h_abs = 0.5 * h
                                continue
                            if x < 1.0 and t + x * h > t:  # end the step at the root, on the dense output
                                t_new = t + x * h
                                dense_eval(x, y, F, y_new)
                                switch_values(t_new, y_new, ext, plates, n_rods, rates)
                            turn_branches(ext, plates, n_rods, rates)
                            rhs_disturbed(t_new, y_new, params, ext, terms, plates, K[N_STAGES])
                            nfev += 1
                        for r in range(n_switches):
                            rates0[r] = rates[r]
                else:
                    factor = MIN_FACTOR if not finite else max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT)
                    h_abs *= factor
                    was_rejected = True
                    rejected += 1
            if not accepted:
                break
            steps += 1
            if kind == KIND_PITCH:
                if y[1] * y_new[1] < 0.0:
                    peak = _peak_between(params, t, y, h, peak)
                peak = max(peak, abs(y_new[0]))
                while k < n_samples and tau[k] <= t_new:
                    _emit(k, tau[k], y_new, params, ext, store, y_out, metrics)
                    k += 1
            elif tau[k] <= t_new:
                if not dense_ready:
                    _dense_coefficients(kind, t, h, y, y_new, K, ystage, F, params, ext, terms, plates)
                    nfev += N_STAGES_EXTENDED - N_STAGES - 1
                while k < n_samples and tau[k] <= t_new:
                    dense_eval((tau[k] - t) / h, y, F, yk)
                    _emit(k, tau[k], yk, params, ext, store, y_out, metrics)
                    k += 1
            for i in range(n):
                y[i] = y_new[i]
                f[i] = K[N_STAGES, i]
            if kind != KIND_PITCH:
                qn = 0.0
                for i in range(Q_SLICE):
                    qn += y_new[i] * y_new[i]
                qn = math.sqrt(qn)
                norm_defect = max(norm_defect, abs(qn - 1.0))
                # q' is homogeneous of degree 1 in q (rhs), so rescaling q rescales it alike
                for i in range(Q_SLICE):
                    y[i] /= qn
                    f[i] /= qn
            t = t_new
        if kind == KIND_PITCH:  # the peak, and the state reached (the end's, or the last accepted one's)
            metrics[0] = peak
            for i in range(n):
                y_out[n_samples - 1, i] = y[i]
        return status, k, nfev, steps, rejected, norm_defect, t

    return integrate_kind


_INTEGRATORS = tuple(_specialised_integrator(kind) for kind in KINDS)
integrate_plain, integrate_gyrostat, integrate_full = _INTEGRATORS
integrate_pitch = _specialised_integrator(KIND_PITCH)
"""The loop for KIND_PITCH: params = p (rhs_pitch), ext = [rows], terms = a (6, 6) work array, tau = [nu0, nu1],
store True, y_out (2, n): row 1 receives the state reached, metrics (1,): the largest |alpha|."""


@njit(cache=True, nogil=True, error_model="numpy")
def integrate(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms, plates):
    """Integrate the attitude dynamics from tau[0] through the sample times tau, with the copy
    of the integrator compiled for the run's right-hand side (rhs_kind(ext)).

    Parameters
    ----------
    params : (N_PARAMS,) float array  Layout P_* of core.integrators.rhs.
    y0 : (7,) or more float array  State at tau[0] = 0: [q, w / n] (+ [z], eccentric orbit)
        (+ [s], spherical damper).
    tau : (N,) float array  Increasing sample times in tau = n t units (rad).
    rtol, atol : float  Tolerances of scipy's DOP853 error norm (tau units).
    max_steps : int  Stop with STATUS_MAX_STEPS after this many step attempts (accepted or
        rejected), so no input can make the loop run unbounded.
    deadline : float  Stop with STATUS_WALL_TIME once the monotonic clock passes it (s, read
        every clock.CHECK_EVERY attempts; inf: no wall-clock budget).
    store : bool  Write the samples into y_out; otherwise fold them into metrics.
    y_out : (N, len(y0)) or (1, len(y0)) float array  Output samples (unnormalised quaternion).
    metrics : (N_METRICS,) float array  Running metrics, used when not store (new_metrics).
    ext, terms, plates : (N_EXT,), (T, N_TERM), (P, N_PLATE) float arrays  Extensions of
        core.integrators.rhs (no_extensions() for none).

    Returns
    -------
    (status, samples, nfev, steps, rejected, max_norm_defect, tau_reached) : samples is the
    number of sample times reached, max_norm_defect the largest | |q| - 1 | removed by the
    projection, tau_reached the end of the last accepted step.
    """
    kind = rhs_kind(ext)
    if kind == KIND_PLAIN:
        return integrate_plain(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms,
                               plates)
    if kind == KIND_GYROSTAT:
        return integrate_gyrostat(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext,
                                  terms, plates)
    return integrate_full(params, y0, tau, rtol, atol, max_steps, deadline, store, y_out, metrics, ext, terms, plates)
