"""The steady budget's peak search (core.pointing.budget): the maximum over one orbit of a function of time.

The function (|angle| per axis, the largest angle, the tilt) is sampled at PEAK_SAMPLES equally spaced instants
and its best sample refined by Brent's bounded method (:func:`maximum_of_samples`). The refinement evaluates it
at one instant at a time through :func:`angles_at_instant`, the arithmetic of core.pointing.budget.angles_at for
a single time, so the peaks are the same numbers as those of the array evaluation.
"""

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

PEAK_SAMPLES = 4096
"""Samples per orbit where peaks are searched before a bounded scalar refinement (xatol 1e-12 of
an orbit), so the peak of a trigonometric polynomial of degree <= 31 is found to rounding."""


def maximum_of_samples(samples: np.ndarray, f: Callable[[float], float], period: float) -> float:
    """max over one period of a function given by its PEAK_SAMPLES dense samples (at t_j = j period / PEAK_SAMPLES)
    and by f(s) (float) at one instant: the best sample, then a bounded refinement around it."""
    t = np.arange(PEAK_SAMPLES) * (period / PEAK_SAMPLES)
    j = int(np.argmax(samples))
    h = period / PEAK_SAMPLES
    return max(float(samples[j]), -_bounded_minimum(lambda s: -f(s), t[j] - h, t[j] + h, 1e-12 * period))


_SQRT_EPS = math.sqrt(2.2e-16)
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))
MAX_REFINEMENTS = 500
"""Function evaluations of one bounded refinement at most (scipy's default maxiter)."""


def _sign(x):
    return 1.0 if x > 0 else -1.0 if x < 0 else 0.0


def _bounded_minimum(f, a, b, xatol):
    """min of f over [a, b] by Brent's bounded method (fminbound: golden sections and parabolic steps; Forsythe,
    Malcolm and Moler 1977), the value only.

    Step for step the arithmetic of scipy.optimize.minimize_scalar(method="bounded", options={"xatol": xatol}), so
    the same evaluations give the same minimum to the last bit, in plain floats instead of numpy scalars (a
    tenth of the overhead per step).
    """
    fulc = a + _GOLDEN * (b - a)
    nfc = xf = fulc
    rat = e = 0.0
    fx = f(xf)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:  # a parabolic fit through the three best points
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if abs(p) < abs(0.5 * q * r) and p > q * (a - xf) and p < q * (b - xf):  # the parabola is acceptable
                rat = (p + 0.0) / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    rat = tol1 * (_sign(xm - xf) + ((xm - xf) == 0))
            else:
                golden = True
        if golden:
            e = (a - xf) if xf >= xm else (b - xf)
            rat = _GOLDEN * e
        x = xf + (_sign(rat) + (rat == 0)) * max(abs(rat), tol1)
        fu = f(x)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= MAX_REFINEMENTS:
            break
    return float(fx)


def angles_at_instant(harmonics: Sequence[Any], n: float) -> Callable[[float], tuple[float, float, float]]:
    """alpha(s) at one instant s (s) as three floats: angles_at's arithmetic for a single time, term by term in
    the same order (libm's cos and sin, the same products and sums), without an array per harmonic."""
    terms = [(h.harmonic * n, tuple(float(x) for x in h.cos_rad), tuple(float(x) for x in h.sin_rad))
             for h in harmonics]

    def alpha(s):
        x = y = z = 0.0
        for kn, c, sn in terms:
            ph = kn * s
            cp, sp = math.cos(ph), math.sin(ph)
            x += cp * c[0] + sp * sn[0]
            y += cp * c[1] + sp * sn[1]
            z += cp * c[2] + sp * sn[2]
        return x, y, z

    return alpha
