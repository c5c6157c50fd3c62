"""A magnet and hysteresis rods in the nonlinear simulator: the input, the kernel's block, the output columns.

:func:`magnetics` describes what a run carries (the field along the orbit, a permanent magnet in
body axes, rods); core.simulation.nonlinear.prepare_run turns it, with :func:`prepare_magnetics`, into the
magnetics block of the kernel's extension vector (layout: core.integrators.magnetics_rhs) and one
state per rod, x = B / Bs. A rod starts demagnetised and magnetised by the field it is in at t = 0:
B(0) is the end of the initial magnetisation curve from (H, B) = (0, 0) to H(0), inside the
limiting loop (:func:`initial_rod_states`). The torque is (m + sum_k B_k V_k / mu0 a_k)
x B in body (principal) axes; the orbit must be circular.

A run with no magnet (zero vector) and only zero-volume rods exerts no magnetic torque: it is
integrated exactly as without magnetics (the same compiled copy, the same states, the same steps),
and its rods are probes: their B is traced afterwards along the sampled H with the same rod model
(core.integrators.magnetics_rhs.trace_rod; it is rate independent, so the path of H is enough, to
the resolution of the samples). Zero-volume rods next to a magnet or real rods are probes too.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from core._validate import finite_array
from core.errors import InputError
from core.integrators import kernels
from core.integrators import magnetics_rhs as mr
from core.magnetics.field import FieldModel, FieldTable, fourier_rows, igrf_table
from core.magnetics.rods import HysteresisRod
from core.orbit import Orbit

__all__ = ["MAX_RODS", "Magnetics", "MagneticsHistory", "PreparedMagnetics", "initial_rod_states", "magnetics",
           "magnetics_history", "magnetics_in_principal_axes", "prepare_magnetics", "with_magnetics"]

ROD_STATE_UNIT = 1.0
"""A rod state of 1 is B = Bs: the state is O(1) and the tolerance means for it what it means for the attitude."""

PROBE_SUBSTEPS = 16
INITIAL_SUBSTEPS = 400
"""RK4 steps in H along the initial magnetisation curve from 0 to H(0) (smooth: ~1e-15 T)."""
"""RK4 steps in H per sample interval when a probe rod's B is traced along the sampled H."""


@dataclass(frozen=True)
class Magnetics:
    """What a run carries: the field along the orbit, a permanent magnet, hysteresis rods.

    Attributes
    ----------
    field : FieldModel  core.magnetics.magnetic_field.
    magnet_a_m2 : (3,) array  Permanent magnet's dipole in body axes (A m^2).
    rods : tuple of HysteresisRod  Axes in body axes.
    """

    field: FieldModel
    magnet_a_m2: np.ndarray
    rods: tuple = ()

    @property
    def exerts_torque(self) -> bool:
        """A magnet or a rod with volume: the run needs the magnetic right-hand side."""
        return bool(np.any(self.magnet_a_m2 != 0.0)) or any(r.volume_m3 > 0.0 for r in self.rods)


MAX_RODS = 64
"""Most rods a run may carry (one state each)."""


def magnetics(field: FieldModel, magnet_a_m2: npt.ArrayLike = (0.0, 0.0, 0.0),
              rods: Sequence[HysteresisRod] = ()) -> Magnetics:
    """A Magnetics after checking its inputs (core.magnetics.magnetic_field, hysteresis_rod; at most MAX_RODS rods)."""
    if not isinstance(field, FieldModel):
        raise InputError(f"field must be a core.magnetics.FieldModel (magnetic_field), found {type(field).__name__}")
    if isinstance(rods, (str, bytes)) or not isinstance(rods, Sequence):
        raise InputError(f"rods must be a sequence of core.magnetics.HysteresisRod, found {rods!r}")
    if len(rods) > MAX_RODS:
        raise InputError(f"rods: expected at most {MAX_RODS} rods, found {len(rods)}")
    for i, r in enumerate(rods):
        if not isinstance(r, HysteresisRod):
            raise InputError(f"rods[{i}] must be a core.magnetics.HysteresisRod, found {type(r).__name__}")
    return Magnetics(field, finite_array(magnet_a_m2, "magnet_a_m2", shape=(3,)), tuple(rods))


def magnetics_in_principal_axes(spec: Magnetics, dcm_body_from_given: npt.ArrayLike) -> Magnetics:
    """The magnet's dipole and the rods' axes given in structure axes G turned into principal axes P:
    v_P = D v_G with D = dcm_body_from_given (core.body.body_axes), as core.disturbances.models.in_principal_axes."""
    from core.body.body_axes import vectors_to_principal

    rods = tuple(replace(r, axis=vectors_to_principal(r.axis, dcm_body_from_given)) for r in spec.rods)
    return replace(spec, magnet_a_m2=vectors_to_principal(spec.magnet_a_m2, dcm_body_from_given), rods=rods)


@dataclass(frozen=True)
class PreparedMagnetics:
    """A run's magnetics in the kernel's terms (see prepare_magnetics).

    Attributes
    ----------
    spec : Magnetics  The input.
    block : (L,) array  The magnetics block appended to the kernel's ext (empty if no torque).
    active : tuple of int  Indices (into spec.rods) of the rods with a state, in state order.
    state_at : int  Index of the first rod state in y.
    table : FieldTable or None  IGRF's table; rows : the dipole's Fourier rows (k, cos, sin) otherwise.
    """

    spec: Magnetics
    block: np.ndarray
    active: tuple
    state_at: int
    table: FieldTable | None
    rows: tuple

    @property
    def exerts_torque(self) -> bool:
        return self.block.size > 0

    def field_block(self) -> np.ndarray:
        """A block with the field and no magnet or rods, for evaluating the field of any run."""
        return _block(self, np.zeros(3), (), 0, 1.0)


def _block(prep: Any, magnet_over_n2: np.ndarray, rods: Sequence[HysteresisRod], state_at: int,
           n2: float) -> np.ndarray:
    header = np.zeros(mr.N_HEADER)
    header[mr.MB_RODS], header[mr.MB_ROD_STATE] = float(len(rods)), float(state_at)
    header[mr.MB_MAGNET:mr.MB_MAGNET + 3] = magnet_over_n2
    records = np.zeros((len(rods), mr.N_ROD))
    for j, r in enumerate(rods):
        records[j, mr.R_AXIS:mr.R_AXIS + 3] = r.axis
        unit = r.saturation_t * ROD_STATE_UNIT
        records[j, mr.R_TORQUE] = unit * r.volume_m3 / (mr.MU0_H_M * n2)
        records[j, mr.R_UNIT] = unit
        records[j, mr.R_HC], records[j, mr.R_BS], records[j, mr.R_K] = r.coercivity_a_m, r.saturation_t, r.k_m_a
    header[mr.MB_RODS_AT] = float(mr.N_HEADER)
    header[mr.MB_FIELD_AT] = float(mr.N_HEADER + records.size)
    if prep.table is not None:
        t = prep.table
        header[mr.MB_FIELD] = mr.FIELD_TABLE
        header[mr.MB_INTERVALS], header[mr.MB_DEGREE] = float(t.coefficients.shape[0]), float(t.degree)
        header[mr.MB_TAU0], header[mr.MB_DTAU] = t.tau0, t.dtau
        field = t.coefficients.ravel()
    else:
        header[mr.MB_FIELD] = mr.FIELD_FOURIER
        header[mr.MB_ROWS] = float(len(prep.rows))
        field = np.array([[k, *c, *s] for k, c, s in prep.rows], dtype=float).reshape(-1)
    return np.concatenate([header, records.ravel(), field])


@dataclass(frozen=True)
class _FieldSource:
    table: FieldTable | None
    rows: tuple


def prepare_magnetics(spec: Magnetics, orbit: Orbit, state_at: int, t_end_s: float) -> PreparedMagnetics:
    """The kernel's block of a run: rods with volume get states from state_at; IGRF tabulated to t_end_s (s)."""
    if not isinstance(spec, Magnetics):
        raise InputError(f"magnetics must be a core.magnetics.Magnetics (magnetics()), found {type(spec).__name__}")
    if not isinstance(orbit, Orbit) or not orbit.is_circular:
        ecc = orbit.eccentricity if isinstance(orbit, Orbit) else math.nan
        raise InputError(f"magnetics needs a circular orbit in the nonlinear simulation: expected eccentricity 0, "
                         f"found {ecc:g}")
    if spec.field.field == "igrf":
        source = _FieldSource(igrf_table(spec.field, orbit, t_end_s), ())
    else:
        source = _FieldSource(None, tuple(fourier_rows(spec.field, orbit)))
    active = tuple(i for i, r in enumerate(spec.rods) if r.volume_m3 > 0.0)
    n2 = orbit.mean_motion_rad_s ** 2
    block = np.zeros(0)
    if spec.exerts_torque:
        block = _block(source, spec.magnet_a_m2 / n2, [spec.rods[i] for i in active], state_at, n2)
    return PreparedMagnetics(spec, block, active, state_at, source.table, source.rows)


def initial_rod_states(prepared: PreparedMagnetics, y0: np.ndarray) -> np.ndarray:
    """Each rod's state x = B / U at t = 0: B on the initial magnetisation curve at H(0) (y0 the initial state)."""
    rods = prepared.spec.rods
    field = np.empty((1, 3))
    ext = np.concatenate([np.zeros(kernels.N_EXT), prepared.field_block()])
    rods_b, rods_h = np.empty((1, len(prepared.active))), np.empty((1, len(prepared.active)))  # written for each rod
    mr.magnetic_columns(np.ascontiguousarray(y0, dtype=float)[None, :], np.zeros(1), ext, kernels.N_EXT, field,
                        rods_b, rods_h)
    out = np.empty(len(prepared.active))
    for s, j in enumerate(prepared.active):
        r = rods[j]
        h0 = float(field[0] @ r.axis) / mr.MU0_H_M
        b0 = mr.trace_rod(np.array([0.0, h0]), 0.0, r.coercivity_a_m, r.saturation_t, r.k_m_a, INITIAL_SUBSTEPS)[-1]
        out[s] = b0 / (r.saturation_t * ROD_STATE_UNIT)
    return out


def _probe_b(rod: HysteresisRod, h: np.ndarray) -> np.ndarray:
    """A zero-volume rod's B along the sampled H: the initial curve to h[0], then the path."""
    b0 = mr.trace_rod(np.array([0.0, h[0]]), 0.0, rod.coercivity_a_m, rod.saturation_t, rod.k_m_a,
                      INITIAL_SUBSTEPS)[-1]
    return np.asarray(mr.trace_rod(np.ascontiguousarray(h), b0, rod.coercivity_a_m, rod.saturation_t, rod.k_m_a,
                                   PROBE_SUBSTEPS))


def with_magnetics(ext: Any, moments: npt.ArrayLike, prepared: PreparedMagnetics) -> Any:
    """The run's core.disturbances.tables.Extensions with the magnetics block appended (X_ON and the
    inverse moments set; X_DISTURBED on: no Jacobi integral) and extra_states counting the rods."""
    from core.disturbances.tables import Extensions

    x = np.array(ext.ext[:kernels.N_EXT], dtype=float)
    i = np.asarray(moments, dtype=float)
    x[kernels.X_ON] = 1.0
    x[kernels.X_INV_IX:kernels.X_INV_IZ + 1] = 1.0 / i
    x[kernels.X_IMAX] = float(np.max(i))
    x[kernels.X_DISTURBED] = 1.0
    out = Extensions(np.concatenate([x, prepared.block]), ext.terms, ext.plates, ext.wheel_n_m_s, ext.damper, True)
    out.extra_states += len(prepared.active)
    return out


@dataclass(frozen=True)
class MagneticsHistory:
    """The magnetic columns of a time history, per sample.

    Attributes
    ----------
    field_body_t : (N, 3)  The field in body (principal) axes (T).
    rod_b_t : (N, R)  Each rod's flux density B (T), rods in input order.
    rod_h_a_m : (N, R)  The field along each rod's axis over mu0, H (A/m).
    probe : (R,) bool  The rod has zero volume: its B was traced along the sampled H, not integrated.
    magnet_a_m2 : (3,)  The magnet's dipole (A m^2, body axes).
    """

    field_body_t: np.ndarray
    rod_b_t: np.ndarray
    rod_h_a_m: np.ndarray
    probe: np.ndarray
    magnet_a_m2: np.ndarray

    def columns(self) -> dict[str, np.ndarray]:
        """Series ``field_body_x_t`` .. ``field_body_z_t`` and ``rod_<k>_b_t``, ``rod_<k>_h_a_m`` (k from 1)."""
        cols = {f"field_body_{ax}_t": self.field_body_t[:, i] for i, ax in enumerate("xyz")}
        for k in range(self.rod_b_t.shape[1]):
            cols[f"rod_{k + 1}_b_t"] = self.rod_b_t[:, k]
            cols[f"rod_{k + 1}_h_a_m"] = self.rod_h_a_m[:, k]
        return cols


def magnetics_history(prepared: PreparedMagnetics, y: np.ndarray, tau: np.ndarray) -> MagneticsHistory:
    """The magnetic columns from the stored states y (N, len) at tau = n t (N,)."""
    rods = prepared.spec.rods
    k = y.shape[0]
    y = np.ascontiguousarray(y, dtype=float)
    tau = np.ascontiguousarray(tau, dtype=float)
    field = np.empty((k, 3))
    b_active = np.empty((k, len(prepared.active)))
    h_active = np.empty((k, len(prepared.active)))
    # the run's own block when it has rod states (their B is read from y), else the field alone
    block = prepared.block if prepared.exerts_torque else prepared.field_block()
    ext = np.concatenate([np.zeros(kernels.N_EXT), block])
    mr.magnetic_columns(y, tau, ext, kernels.N_EXT, field, b_active, h_active)
    b = np.empty((k, len(rods)))
    h = np.empty((k, len(rods)))
    probe = np.array([r.volume_m3 == 0.0 for r in rods], dtype=bool)
    for j, r in enumerate(rods):
        h[:, j] = field @ r.axis / mr.MU0_H_M
        if probe[j]:
            b[:, j] = _probe_b(r, h[:, j]) if k else np.zeros(0)
    if prepared.exerts_torque:
        for s, j in enumerate(prepared.active):
            b[:, j] = b_active[:, s]
            h[:, j] = h_active[:, s]
    return MagneticsHistory(field, b, h, probe, prepared.spec.magnet_a_m2.copy())
