"""Many MuJoCo hopper simulations at once, across threads.

:func:`simulate_many` runs N configurations (different parameters, seeds or initial phases)
through ``mujoco.rollout`` on a thread pool. It uses exactly the engine of
:func:`hopper_mj.simulate` (the same plan, the same chunked rollout, the same recorder), so
each result is bit-identical to running that configuration alone. Threads need the native
suction callback (:mod:`hopper_mj.physics.native`): a Python callback holds the GIL, so with it the
batch runs on the calling thread.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

from hopper_mj.engine.runner import RunPlan, advance, finish, plan, split_kwargs
from hopper_mj.engine.trajectory import Trajectory
from hopper_mj.physics import callback
from hopper_mj.physics.params import HopperParams


def default_threads() -> int:
    """The cores this process may use."""
    return max(1, len(os.sched_getaffinity(0)))


LAYOUT_SIZES = ("nq", "nv", "na", "nu", "nsensordata", "njnt", "nbody", "ngeom", "nsite",
                "nbvh", "nmocap", "neq", "ntendon", "nplugin", "npluginstate", "nuserdata")
"""Model sizes that shape an MjData: mujoco.rollout (4.2) refuses models of one call whose
data layouts differ (a heightfield's model has more geoms and bounding volumes)."""


def _signature(p: RunPlan) -> tuple[int, ...]:
    """Plans that may share one rollout: the same steps, sampling and data layout."""
    m = p.model
    return (p.n_steps, p.steps_per_sample, p.stepper.data.nbuffer,
            *(getattr(m, k) for k in LAYOUT_SIZES))


def plans_for(configs: Sequence[Mapping[str, Any]]) -> list[RunPlan]:
    """One :class:`RunPlan` per configuration (``hopper_mj.simulate`` keywords)."""
    out = []
    for i, cfg in enumerate(configs):
        if not isinstance(cfg, Mapping):
            raise ValueError(f"configs[{i}] is {type(cfg).__name__}, not a dict of "
                             "hopper_mj.simulate keywords")
        fields, run_opts = split_kwargs(dict(cfg))
        run_opts.setdefault("duration_s", 0.3)
        p = plan(HopperParams(**fields), **run_opts)
        p.label = f"run {i} of the batch (seed {p.seed}, {p.params.substrate}, " \
                  f"{p.params.resolved_frequency_hz:g} Hz)"
        out.append(p)
    return out


def simulate_many(configs: Sequence[Mapping[str, Any]], *, nthread: int | None = None,
                  native: bool | None = None) -> list[Trajectory]:
    """Run every configuration and return their trajectories, in order.

    ``configs`` are dicts of :func:`hopper_mj.simulate` keywords. Runs with the same step
    count and model size go through one rollout on ``nthread`` threads (default: the
    cores available); others in further groups. ``native`` as in
    :func:`hopper_mj.physics.callback.installed`; without the native callback the batch runs on one
    thread (with a warning), results unchanged.
    """
    if len(configs) == 0:
        raise ValueError("configs is empty: nothing to simulate")
    n = default_threads() if nthread is None else int(nthread)
    if n < 1:
        raise ValueError(f"nthread={nthread!r} must be >= 1")
    plans = plans_for(configs)
    groups: dict[tuple[int, ...], list[RunPlan]] = {}
    for p in plans:
        groups.setdefault(_signature(p), []).append(p)
    for group in groups.values():
        threads = min(n, len(group))
        if threads > 1 and callback.native_pointer([p.model for p in group], native) is None:
            warnings.warn("the native suction callback is unavailable or disagrees with the "
                          "Python law on these models: running the batch on one thread (a "
                          "Python callback holds the GIL)", stacklevel=2)
            threads = 1
        advance(group, nthread=threads if threads > 1 else 0, native=native)
    return [finish(p) for p in plans]
