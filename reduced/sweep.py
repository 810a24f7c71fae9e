"""Vectorised parameter sweeps of the paper scheme: every point stepped at once with numpy.

The sweep runs :func:`reduced.integrate.paper_kernel` (the very kernel of a single
``simulate(method="paper")``) over all points, and accumulates the metrics on the fly with
the building blocks of :mod:`reduced.metrics`, so a sweep point equals the per-point
``simulate(...).metrics()`` to rounding of the speed sum (tested to 1e-12).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from reduced import metrics as M
from reduced.integrate import (
    DTAU_PAPER,
    Batch,
    n_steps_for,
    paper_kernel,
    tau_grid,
)
from reduced.params import ReducedParams
from reduced.validate import check_real

METRIC_NAMES: tuple[str, ...] = (
    "speed_a_omega", "median_hop_height_a", "max_hop_height_a", "n_flights",
    "touchdown_interval", "gait_period", "contact_fraction", "liftoff_phase_rad",
)


def grid_points(base: ReducedParams | None = None, **axes: Sequence[float]
                ) -> tuple[list[ReducedParams], tuple[int, ...]]:
    """The Cartesian product of ``axes`` (name -> values) over ``base``, C order, and its shape."""
    base = ReducedParams() if base is None else base
    names = list(axes)
    values = [np.asarray(axes[n], dtype=float).ravel() for n in names]
    pts = [base.replace(**dict(zip(names, map(float, combo), strict=True)))
           for combo in itertools.product(*values)]
    return pts, tuple(v.size for v in values)


def _padded(rows: np.ndarray, values: np.ndarray, n_rows: int) -> np.ndarray:
    """NaN-padded (n_rows, K) array of ``values`` grouped by ``rows`` (order kept in a row)."""
    order = np.argsort(rows, kind="stable")
    rows, values = rows[order], values[order]
    counts = np.bincount(rows, minlength=n_rows)
    out = np.full((n_rows, max(int(counts.max(initial=0)), 1)), np.nan)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    out[rows, np.arange(rows.size) - start[rows]] = values
    return out


class _MetricsRecorder:
    """Accumulates, step by step, what :func:`reduced.metrics.trajectory_metrics` needs."""

    def __init__(self, batch: Batch, n_steps: int, dtau: float, transient_tau: float):
        n = len(batch)
        self.tau = tau_grid(n_steps, dtau)
        self.transient_tau = transient_tau
        self.w = M.speed_weights(self.tau, transient_tau)
        self.late = self.tau > transient_tau
        self.speed = np.zeros(n)
        self.tmp = np.zeros(n)
        self.zmax = np.zeros(n)
        self.events: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = []
        # strobe samples: point i needs the states at steps j and j + 1 of each strobe time
        tau_end = float(self.tau[-1])
        start = M.gait_window_start(tau_end, transient_tau)
        times = [M.strobe_times(tau_end, phi0=float(ph), transient_tau=start)
                 for ph in batch.phi0]
        s_max = max((t.size for t in times), default=0)
        self.lo = np.full((n, s_max, 3), np.nan)
        self.hi = np.full((n, s_max, 3), np.nan)
        self.weight = np.full((n, s_max), np.nan)
        need: dict[int, list[tuple[int, int, int]]] = {}
        for i, t in enumerate(times):
            j, w = M.grid_index_weight(self.tau, t)
            self.weight[i, : t.size] = w
            for slot, jj in enumerate(j):
                need.setdefault(int(jj), []).append((i, slot, 0))
                need.setdefault(int(jj) + 1, []).append((i, slot, 1))
        self.need = {k: tuple(np.array(c) for c in zip(*v, strict=True)) for k, v in need.items()}

    def start(self, x, z, vx, vz, contact) -> None:  # noqa: ANN001
        self.initial = contact.copy()
        self.prev = self.initial
        self._sample(0, x, z, vx, vz)

    def record(self, n, x, z, vx, vz, contact) -> None:  # noqa: ANN001
        # an event is the first sample of a new phase (as events_from_contact); the apex of
        # a flight is the running max of z since its lift-off, read at its touchdown
        idx = np.flatnonzero(contact != self.prev)
        if idx.size:
            self.events.append((n, idx, contact[idx], self.zmax[idx]))
            self.zmax[idx] = 0.0
        self.prev = contact  # the kernel makes a new array each step
        self._sample(n, x, z, vx, vz)

    def _sample(self, n, x, z, vx, vz) -> None:  # noqa: ANN001
        np.maximum(self.zmax, z, out=self.zmax)
        if self.w[n] != 0.0:
            np.multiply(x, self.w[n], out=self.tmp)
            self.speed += self.tmp
        if n in self.need:
            pts, slots, which = self.need[n]
            state = np.stack([z[pts], vx[pts], vz[pts]], axis=-1)
            lo, hi = which == 0, which == 1
            self.lo[pts[lo], slots[lo]] = state[lo]
            self.hi[pts[hi], slots[hi]] = state[hi]

    def _late_contact_samples(self, step: np.ndarray, idx: np.ndarray, down: np.ndarray
                              ) -> np.ndarray:
        """Per point, the number of samples after the transient spent in contact."""
        n_pts, t_len = self.initial.size, self.tau.size
        first_late = int(np.argmax(self.late)) if self.late.any() else t_len
        order = np.lexsort((step, idx))
        step, idx, down = step[order], idx[order], down[order]
        nxt = np.full(step.size, t_len)
        same = idx[1:] == idx[:-1]
        nxt[:-1][same] = step[1:][same]
        span = np.maximum(nxt - np.maximum(step, first_late), 0) * down
        count = np.bincount(idx, weights=span, minlength=n_pts)
        first = np.full(n_pts, t_len)
        first[idx[::-1]] = step[::-1]  # first event of each point
        count += np.maximum(first - first_late, 0) * self.initial
        return count

    def finish(self, batch: Batch, strobe_tol: float) -> dict[str, np.ndarray]:
        n = len(batch)
        if self.events:
            step = np.concatenate([np.full(e[1].size, e[0]) for e in self.events])
            idx, down, apex = (np.concatenate(c) for c in list(zip(*self.events, strict=True))[1:])
        else:
            step, idx = np.zeros(0, dtype=int), np.zeros(0, dtype=int)
            down, apex = np.zeros(0, dtype=bool), np.zeros(0)
        order = np.lexsort((step, idx))  # per point, in time
        step, idx, down, apex = step[order], idx[order], down[order], apex[order]
        t_ev = self.tau[step]
        late = t_ev > self.transient_tau
        # the flight a touchdown ends began at the point's previous event, if a lift-off
        prev_to = np.zeros(step.size, dtype=bool)
        prev_to[1:] = (idx[1:] == idx[:-1]) & ~down[:-1]
        start = np.full(step.size, -np.inf)
        start[1:] = t_ev[:-1]
        to_rows = ~down & late
        takeoffs = _padded(idx[to_rows], t_ev[to_rows], n)
        flights = down & prev_to & (start > self.transient_tau)  # completed, begun late
        apexes = _padded(idx[flights], apex[flights], n)
        td_rows = down & late
        touchdown_phase = M.motor_phase(t_ev[td_rows], batch.phi0[idx[td_rows]])
        med, mx = M.hop_height_stats(apexes)
        samples = M.lerp(self.lo, self.hi, self.weight[..., None])
        n_late = int(np.count_nonzero(self.late))
        return {
            "speed_a_omega": self.speed,
            "median_hop_height_a": med,
            "max_hop_height_a": mx,
            "n_flights": np.count_nonzero(np.isfinite(takeoffs), axis=-1),
            "touchdown_interval": M.touchdown_interval(takeoffs),
            "gait_period": M.gait_period(samples, strobe_tol),
            "contact_fraction": (self._late_contact_samples(step, idx, down) / n_late
                                 if n_late else np.full(n, np.nan)),
            "liftoff_phase_rad": M.liftoff_phase(takeoffs, batch.phi0),
            "touchdown_phase_rad": _padded(idx[td_rows], touchdown_phase, n),
        }


@dataclass(frozen=True)
class SweepResult:
    """Metrics of every sweep point, as arrays of ``shape`` (the grid's, or (N,) for a list).

    ``touchdown_phase_rad`` has an extra last axis: the motor phase (tau + phi0) mod 2 pi of
    every touchdown after the transient, NaN-padded (the bifurcation data).
    """

    points: list[ReducedParams]
    shape: tuple[int, ...]
    periods: float
    dtau: float
    position_update: str
    metrics: dict[str, np.ndarray] = field(repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.metrics[name]

    def point_metrics(self, i: int) -> dict[str, float | int]:
        """The metrics of point ``i`` (flat index) as the dict ``trajectory_metrics`` returns."""
        flat = {k: v.reshape(-1, *v.shape[len(self.shape):]) for k, v in self.metrics.items()}
        return {k: flat[k][i].item() for k in METRIC_NAMES}


def sweep(points: Iterable[ReducedParams] | Mapping[str, Sequence[float]],
          periods: float = 25.0, dtau: float = DTAU_PAPER, *, position_update: str = "new",
          base: ReducedParams | None = None, transient_tau: float = M.TRANSIENT_TAU,
          strobe_tol: float | None = None) -> SweepResult:
    """Run the paper scheme for many parameter points at once and return their metrics.

    ``points`` is a list of ReducedParams, or a mapping name -> values whose Cartesian
    product (over ``base``) is the grid, e.g. ``sweep({"gamma": g, "alpha_z": a})``.
    Points with different cutoff laws run as separate batches.
    """
    check_real("periods", periods, lo=0.0, lo_open=True)
    check_real("dtau", dtau, lo=0.0, hi=1.0, lo_open=True)
    if isinstance(points, Mapping):
        pts, shape = grid_points(base, **points)
    else:
        pts = list(points)
        shape = (len(pts),)
    if not pts:
        raise ValueError("points=[] is empty; give at least one ReducedParams")
    for p in pts:
        if not isinstance(p, ReducedParams):
            raise ValueError(f"points contains {p!r}, not a ReducedParams")
    tol = M.STROBE_TOL if strobe_tol is None else float(strobe_tol)
    n_steps = n_steps_for(periods, dtau)
    out: dict[str, np.ndarray] = {}
    for law in sorted({p.cutoff for p in pts}):
        rows = np.array([i for i, p in enumerate(pts) if p.cutoff == law])
        batch = Batch.of([pts[i] for i in rows])
        rec = _MetricsRecorder(batch, n_steps, dtau, transient_tau)
        paper_kernel(batch, n_steps, dtau, position_update, rec)
        for k, v in rec.finish(batch, tol).items():
            if k not in out:
                out[k] = np.full((len(pts), *v.shape[1:]), np.nan)
            elif v.shape[1:] != out[k].shape[1:]:  # widen a padded axis
                wide = max(v.shape[1], out[k].shape[1])
                out[k] = np.pad(out[k], ((0, 0), (0, wide - out[k].shape[1])),
                                constant_values=np.nan)
                v = np.pad(v, ((0, 0), (0, wide - v.shape[1])), constant_values=np.nan)
            out[k][rows] = v
    for k in ("n_flights", "touchdown_interval", "gait_period"):
        out[k] = out[k].astype(int)
    shaped = {k: v.reshape(*shape, *v.shape[1:]) for k, v in out.items()}
    return SweepResult(pts, shape, float(periods), float(dtau), position_update, shaped)
