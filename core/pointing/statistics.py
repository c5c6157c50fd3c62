"""The ECSS pointing budget: error indices at a probability, under a statistical interpretation, per source.

Entry point: :func:`pointing_statistics` (or :func:`ecss_budget`, which also builds the plant and the
steady budget). Each source s contributes to the error e(t) (rad, body axes)

    f_s [ b_s + sum_k Re(X_sk e^{i k n t}) ] + f_s N_s(t),

b_s and X_sk its steady response (core.pointing.budget), N_s stationary Gaussian noise through the linear
model (core.pointing.noise), f_s its ensemble factor (core.pointing.sources; 1 without a scale). An index
(core.pointing.indices) filters each part exactly: X_sk by its gain at k n, the noise's covariance by the
windowed integrals, the bias by the gain at 0.

* Per source and axis: mean_rad = E[f] H(0) b (mean over time and ensemble) and std_rad, the standard
  deviation over time and ensemble: std^2 = E[f^2] (|H(0) b|^2 + 1/2 sum_k |H(k n) X_k|^2 + var(N)) - mean^2.
* Interpretations (ESSB-HB-E-003): ``mixed``, time and ensemble pooled (t uniform over the orbit, f and the
  noise drawn); ``temporal``, the worst ensemble member's fraction of time; ``ensemble``, the worst
  instant's fraction of the ensemble. Temporal needs bounded ensemble distributions.
* Methods: ``advanced``, the quantile of |index| (per axis) of the actual distribution
  (core.pointing.distributions); ``simplified``, |sum of means| + n_P sqrt(sum of variances),
  n_P = sqrt(2) erfinv(p), pooled over time and ensemble whatever the interpretation.
* line_of_sight u: |e x u|, the planar error perpendicular to u, with the same statistics (the
  simplified method applies the same formula to the planar mean's norm and the sum of both variances).
"""

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.special import erfinv

from core._records import frozen_dataclass
from core._validate import finite_array
from core.body.inertia import principal_moments
from core.errors import InputError, UnboundedScaleError
from core.pointing import distributions as dist
from core.pointing.budget import design_plant, pointing_budget
from core.pointing.indices import IndexSpec, gain, index_spec
from core.pointing.noise import index_covariance, noise_model
from core.pointing.sources import RandomBodyTorque, scale_of, unscaled

INTERPRETATIONS = ("mixed", "temporal", "ensemble")
METHODS = ("advanced", "simplified")
MAX_INDICES = 16
"""Most indices in one request (count)."""


@frozen_dataclass
class StatisticsSpec:
    """What the budget evaluates (all angles in rad).

    indices : tuple of IndexSpec.  probability : float in (0, 1).
    interpretation : mixed, temporal or ensemble.  method : advanced or simplified.
    line_of_sight : (3,) unit vector in the reported body axes, or None.
    requirements_rad : tuple aligned with indices: (3,) per-axis bound of |index| (rad), or None.
    line_of_sight_requirements_rad : tuple aligned with indices: bound of the line-of-sight error (rad), or None.
    """

    indices: tuple
    probability: float
    interpretation: str = "mixed"
    method: str = "advanced"
    line_of_sight: tuple | None = None
    requirements_rad: tuple = ()
    line_of_sight_requirements_rad: tuple = ()

    @property
    def n_p(self) -> float:
        """n_P = sqrt(2) erfinv(p): the Gaussian's |x| / sigma at probability p."""
        return math.sqrt(2.0) * float(erfinv(self.probability))


def statistics_spec(indices: Sequence[Any], probability: float, interpretation: str = "mixed",
                    method: str = "advanced", line_of_sight: npt.ArrayLike | None = None,
                    requirements_rad: Mapping[str, Any] | None = None,
                    line_of_sight_requirements_rad: Mapping[str, float] | None = None) -> StatisticsSpec:
    """A checked StatisticsSpec.

    indices : IndexSpec, or mappings / tuples (index, window_s, separation_s) (s).
    requirements_rad : {index name: (3,) per-axis bound (rad)}, applied to every index of that name.
    line_of_sight_requirements_rad : {index name: bound (rad)} of the line-of-sight error.
    Raises InputError with expected vs found.
    """
    specs = []
    for item in indices:
        if isinstance(item, IndexSpec):
            specs.append(index_spec(item.index, item.window_s, item.separation_s))
        elif isinstance(item, Mapping):
            specs.append(index_spec(**item))
        else:
            specs.append(index_spec(*item))
    if not 1 <= len(specs) <= MAX_INDICES:
        raise InputError(f"statistics needs 1 to {MAX_INDICES} indices, found {len(specs)}")
    try:
        p = float(probability)
    except (TypeError, ValueError):
        raise InputError(f"probability must be a number, found {probability!r}") from None
    if not 0.0 < p < 1.0:
        raise InputError(f"probability must lie strictly between 0 and 1, found {p!r}")
    if interpretation not in INTERPRETATIONS:
        raise InputError(f"interpretation must be one of {', '.join(INTERPRETATIONS)}, found {interpretation!r}")
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, found {method!r}")
    los = None
    if line_of_sight is not None:
        u = finite_array(line_of_sight, "line_of_sight", shape=(3,))
        size = float(np.linalg.norm(u))
        if not abs(size - 1.0) <= 1e-6:
            raise InputError(f"line_of_sight must be a unit vector, found norm {size:g}")
        los = tuple(float(x) for x in u / size)
    names = {s.index for s in specs}
    req = dict(requirements_rad or {})
    los_req = dict(line_of_sight_requirements_rad or {})
    for key in list(req) + list(los_req):
        if key not in names:
            raise InputError(f"a requirement for {key!r} names no index of the budget (expected one of "
                             f"{', '.join(sorted(names))})")
    if los_req and los is None:
        raise InputError("a line-of-sight requirement needs line_of_sight, found none")
    reqs: list[tuple[float, ...] | None] = []
    for s in specs:
        if s.index in req:
            r = finite_array(np.broadcast_to(np.asarray(req[s.index], dtype=float), (3,)),
                             f"requirements {s.index}", shape=(3,))
            if np.any(r < 0):
                raise InputError(f"requirements {s.index} must be >= 0, found {r.tolist()}")
            reqs.append(tuple(float(x) for x in r))
        else:
            reqs.append(None)
    los_reqs: list[float | None] = []
    for s in specs:
        if s.index in los_req:
            v = float(finite_array(los_req[s.index], f"line-of-sight requirement {s.index}", shape=()))
            if v < 0:
                raise InputError(f"line-of-sight requirement {s.index} must be >= 0, found {v:g}")
            los_reqs.append(v)
        else:
            los_reqs.append(None)
    return StatisticsSpec(tuple(specs), p, interpretation, method, los, tuple(reqs), tuple(los_reqs))


@frozen_dataclass
class StatisticsSource:
    """One source as the statistics see it (angles in rad, in the plant's body axes).

    harmonics : tuple of (k, cos_rad (3,), sin_rad (3,))  Its steady response e = sum cos cos(k n t) + sin sin(k n t);
        k = 0 is the bias. Empty for pure noise.
    psd_n2_m2_per_hz : (3, 3) or None  Torque noise PSD (N^2 m^2 / Hz); corner_frequency_hz (Hz) or None.
    scale : UniformScale, NormalScale or None (f = 1).
    bounded, reason, mode : the steady budget's verdict (False: a resonance or zero static stiffness).
    """

    name: str
    kind: str
    harmonics: tuple = ()
    psd_n2_m2_per_hz: Any = None
    corner_frequency_hz: float | None = None
    scale: Any = None
    bounded: bool = True
    reason: str | None = None
    mode: str | None = None


def statistics_sources(budget: Any, disturbances: Sequence[Any]) -> tuple:
    """StatisticsSource per line of a steady budget (core.pointing.budget.PointingBudget, principal axes).

    budget.sources are the disturbances in order, then ``eccentricity`` if the orbit has it; each
    disturbance brings its scale (core.pointing.sources.with_scale) and, for random_body, its noise.
    """
    out = []
    for i, s in enumerate(budget.sources):
        d = disturbances[i] if i < len(disturbances) else None
        base: Any = unscaled(d) if d is not None else None
        noise = isinstance(base, RandomBodyTorque)
        harmonics = () if noise else tuple((int(h.harmonic), np.asarray(h.cos_rad, dtype=float),
                                             np.asarray(h.sin_rad, dtype=float)) for h in s.harmonics)
        out.append(StatisticsSource(
            s.name, s.kind, harmonics, base.psd_n2_m2_per_hz if noise else None,
            base.corner_frequency_hz if noise else None, scale_of(d) if d is not None else None,
            bool(s.bounded), s.reason, s.resonant_mode))
    return tuple(out)


@frozen_dataclass
class SourceIndexStatistics:
    """One source's part of one index: mean and standard deviation per axis over time and ensemble (rad).

    bounded False (a resonance, a zero static stiffness, noise on an undamped mode): reason and mode say why and
    mean_rad, std_rad are None.
    """

    name: str
    kind: str
    bounded: bool
    reason: str | None
    mode: str | None
    mean_rad: tuple | None
    std_rad: tuple | None


@frozen_dataclass
class IndexStatistics:
    """One index of the budget.

    total_rad : (3,) per-axis bound of |index| at the probability (rad), None when unbounded.
    line_of_sight_rad : bound of |index x u| (rad), None without a line of sight or when unbounded.
    bounded False: source and mode name the first source with an infinite variance or amplitude.
    requirement_rad, compliant, margin_rad : the per-axis requirement, all axes within it, requirement - total
        (rad); None without a requirement (compliant False when unbounded).
    """

    index: str
    window_s: float | None
    separation_s: float | None
    bounded: bool
    reason: str | None
    source: str | None
    mode: str | None
    total_rad: tuple | None
    line_of_sight_rad: float | None
    sources: tuple
    requirement_rad: tuple | None
    compliant: bool | None
    margin_rad: tuple | None
    line_of_sight_requirement_rad: float | None = None
    line_of_sight_compliant: bool | None = None
    line_of_sight_margin_rad: float | None = None


@frozen_dataclass
class PointingStatistics:
    """The ECSS budget: one IndexStatistics per requested index, and what it assumed."""

    indices: tuple
    probability: float
    n_p: float
    interpretation: str
    method: str
    line_of_sight: tuple | None
    notes: tuple


def _check_temporal(sources):
    for s in sources:
        if s.scale is not None and not s.scale.bounded:
            raise UnboundedScaleError(
                "the temporal interpretation takes the worst ensemble member, so every ensemble distribution must be "
                f"bounded: expected a uniform scale (or none), found {s.scale.kind} on source {s.name!r}")


def _plane(u):
    """Two unit vectors (3, 2) completing u to a right-handed orthonormal basis: e x u's components."""
    u = np.asarray(u, dtype=float)
    a = np.eye(3)[int(np.argmin(np.abs(u)))]
    v1 = np.cross(u, a)
    v1 /= np.linalg.norm(v1)
    return np.stack([v1, np.cross(u, v1)], axis=1)


class _Filtered:
    """One source through one index, in the reported axes: bias (3,), harmonics (K,), amplitudes (K, 3),
    covariance (3, 3) (rad, rad^2)."""

    def __init__(self, source, spec, n, rot, noise):
        self.source = source
        bias = np.zeros(3)
        ks, amps = [], []
        for k, c, s in source.harmonics:
            if k == 0:
                bias = bias + np.asarray(c, dtype=float)
            else:
                ks.append(k)
                amps.append(np.asarray(c, dtype=float) - 1j * np.asarray(s, dtype=float))
        bias = bias * gain(spec, np.zeros(1)).real[0]
        if ks:
            amps = list(gain(spec, n * np.array(ks, dtype=float))[:, None] * np.array(amps))
        self.harmonics = np.array(ks, dtype=np.int64)
        self.bias = rot @ bias
        self.amplitudes = (np.array(amps).reshape(-1, 3) @ rot.T) if amps else np.zeros((0, 3), dtype=complex)
        cov = np.zeros((3, 3)) if noise is None else index_covariance(noise, spec)
        self.covariance = rot @ cov @ rot.T
        sc = source.scale
        self.mean_f = 1.0 if sc is None else sc.mean
        self.second_f = 1.0 if sc is None else sc.second_moment

    def moments(self, v):
        """(mean (d,), variance (d,)) over time and ensemble of the error projected on the columns of v (3, d)."""
        b = self.bias @ v
        a = self.amplitudes @ v
        cov = v.T @ self.covariance @ v
        ms = b * b + 0.5 * np.sum(np.abs(a) ** 2, axis=0) + cov.diagonal()
        mean = self.mean_f * b
        return mean, np.maximum(self.second_f * ms - mean * mean, 0.0)

    def term(self, v):
        return dist.Term(self.source.name, self.bias @ v, self.harmonics, self.amplitudes @ v,
                         v.T @ self.covariance @ v, self.source.scale)

    def axis_term(self, a):
        """term(e_a): the components of axis a, taken instead of projected (the same numbers)."""
        return dist.Term(self.source.name, self.bias[a:a + 1], self.harmonics, self.amplitudes[:, a:a + 1],
                         self.covariance[a:a + 1, a:a + 1], self.source.scale)


def _verdict(total, requirement):
    if requirement is None:
        return None, None
    if total is None:
        return False, None
    t, r = np.atleast_1d(total), np.atleast_1d(requirement)
    margin = r - t
    ok = bool(np.all(margin >= 0.0))
    return ok, (float(margin[0]) if np.ndim(requirement) == 0 else tuple(float(x) for x in margin))


def pointing_statistics(plant: Any, sources: Sequence[StatisticsSource], spec: StatisticsSpec, *,
                        mean_motion_rad_s: float | None = None, axes_dcm: npt.ArrayLike | None = None
                        ) -> PointingStatistics:
    """The ECSS budget of the sources through the plant (see the module docstring).

    Parameters
    ----------
    plant : the linear model x' = A x + B u, e = C x (core.pointing.noise.plant_matrices): a LinearPlant, an
        object with a, b, c, or a tuple (A, B, C); its modes name an undamped mode the noise drives.
    sources : StatisticsSource per source (:func:`statistics_sources` of a steady budget).
    spec : StatisticsSpec (:func:`statistics_spec`).
    mean_motion_rad_s : n (rad/s); default plant.mean_motion_rad_s.
    axes_dcm : (3, 3) or None  The axes the answer is given in: reported e = axes_dcm @ e_plant (for structure
        axes, D^T with D = dcm_body_from_given); line_of_sight is in the reported axes.

    Raises UnboundedScaleError for a normal scale under the temporal interpretation.
    """
    n = float(mean_motion_rad_s if mean_motion_rad_s is not None else plant.mean_motion_rad_s)
    rot = np.eye(3) if axes_dcm is None else finite_array(axes_dcm, "axes_dcm", shape=(3, 3))
    if spec.interpretation == "temporal":
        _check_temporal(sources)
    models = {i: noise_model(plant, s.psd_n2_m2_per_hz, s.corner_frequency_hz)
              for i, s in enumerate(sources) if s.psd_n2_m2_per_hz is not None}
    trouble = []
    for i, s in enumerate(sources):
        if not s.bounded:
            trouble.append((i, s.reason, s.mode))
        elif i in models and not models[i].bounded:
            trouble.append((i, models[i].reason, models[i].mode))
    bad = {i: (r, m) for i, r, m in trouble}
    axes = np.eye(3)
    plane = None if spec.line_of_sight is None else _plane(spec.line_of_sight)
    advanced = spec.method == "advanced"
    out = []
    for j, ix in enumerate(spec.indices):
        filtered = {i: _Filtered(s, ix, n, rot, models.get(i)) for i, s in enumerate(sources) if i not in bad}
        rows = []
        for i, s in enumerate(sources):
            if i in bad:
                rows.append(SourceIndexStatistics(s.name, s.kind, False, bad[i][0], bad[i][1], None, None))
                continue
            mean, var = filtered[i].moments(axes)
            rows.append(SourceIndexStatistics(s.name, s.kind, True, None, None, tuple(float(x) for x in mean),
                                              tuple(float(x) for x in np.sqrt(var))))
        req = spec.requirements_rad[j] if j < len(spec.requirements_rad) else None
        los_req = spec.line_of_sight_requirements_rad[j] if j < len(spec.line_of_sight_requirements_rad) else None
        if trouble:
            i, reason, mode = trouble[0]
            name = sources[i].name
            out.append(IndexStatistics(ix.index, ix.window_s, ix.separation_s, False, f"{name}: {reason}", name, mode,
                                       None, None, tuple(rows), req, None if req is None else False, None,
                                       los_req, None if los_req is None else False, None))
            continue
        parts = list(filtered.values())
        if advanced:
            total = tuple(float(dist.quantile([f.axis_term(a) for f in parts], spec.probability,
                                              spec.interpretation)) for a in range(3))
            los = None if plane is None else float(dist.quantile([f.term(plane) for f in parts], spec.probability,
                                                                 spec.interpretation))
        else:
            total = _simplified(parts, axes, spec.n_p, per_axis=True)
            los = None if plane is None else _simplified(parts, plane, spec.n_p, per_axis=False)
        ok, margin = _verdict(total, req)
        los_ok, los_margin = _verdict(los, los_req)
        out.append(IndexStatistics(ix.index, ix.window_s, ix.separation_s, True, None, None, None, total, los,
                                   tuple(rows), req, ok, margin, los_req, los_ok, los_margin))
    return PointingStatistics(tuple(out), spec.probability, spec.n_p, spec.interpretation, spec.method,
                              spec.line_of_sight, _notes(spec))


def _simplified(parts, v, n_p, per_axis):
    """|sum of means| + n_P sqrt(sum of variances): per column of v, or for the planar error's norm."""
    mean = np.zeros(v.shape[1])
    var = np.zeros(v.shape[1])
    for f in parts:
        m, s2 = f.moments(v)
        mean += m
        var += s2
    if per_axis:
        return tuple(float(x) for x in np.abs(mean) + n_p * np.sqrt(var))
    return float(np.linalg.norm(mean) + n_p * math.sqrt(float(np.sum(var))))


def _notes(spec):
    notes = ["e(t): the linear model's angles; harmonics pass each index's filter exactly, noise through its "
             "windowed covariance (Lyapunov and exact window integrals)"]
    if spec.method == "advanced":
        notes.append("advanced: the quantile of |index| of the distribution over time (uniform over the orbit, "
                     "harmonics phase-locked to it), the ensemble factors and the Gaussian noise, on a grid")
    else:
        notes.append("simplified: |sum of means| + n_P sqrt(sum of variances), pooled over time and ensemble "
                     "whatever the interpretation; the sources are taken as uncorrelated")
    notes.append({"mixed": "mixed: time and ensemble pooled",
                  "temporal": "temporal: the worst ensemble member (a corner of the box of bounded factors), the "
                              "fraction p of the time",
                  "ensemble": "ensemble: the worst instant, the fraction p of the ensemble"}[spec.interpretation])
    return tuple(notes)


def ecss_budget(moments: npt.ArrayLike, orbit: Any, disturbances: Sequence[Any], spec: StatisticsSpec, *,
                plant: Any = None, rate_damping_n_m_s: npt.ArrayLike | float | None = None,
                wheel_momentum_n_m_s: npt.ArrayLike | None = None, damper: object = None,
                axes_dcm: npt.ArrayLike | None = None) -> tuple[Any, PointingStatistics]:
    """(steady budget, statistics): core.pointing.budget.pointing_budget and :func:`pointing_statistics` on one
    plant (default design_plant of the damper and wheel). Disturbances may carry scales (with_scale) and include
    RandomBodyTorque (zero in the steady budget)."""
    m = principal_moments(moments)
    if plant is None:
        plant = design_plant(m, orbit.mean_motion_rad_s, rate_damping_n_m_s, wheel_momentum_n_m_s, damper)
    budget = pointing_budget(m, orbit, disturbances, plant=plant)
    return budget, pointing_statistics(plant, statistics_sources(budget, disturbances), spec, axes_dcm=axes_dcm)
