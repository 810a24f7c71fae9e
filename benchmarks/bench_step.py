"""Step cost of the hopper on the plane bed, the recorded run, and batch throughput.

Prints, for the default model (poppy seeds, 5.5 V, free joint, RK4, so the passive
callback runs 4 times per step), all in this one process and as ratios:
  - free runs from the start keyframe: the bare MuJoCo step (no callback), with the
    native (C) suction callback, the same with the local suction law (suction_model="local":
    what the pressure field's solve costs),
        with the native law evaluated but not applied ("dry": the
    callback's own cost, without the extra constraint-solver work the suction's forces
    cause), with the Python reference callback; MuJoCo's profiling timers off in every row
    (as hopper_mj steps: hopper_mj.physics.callback.timers_off), and one more bare row with
    the clock the mujoco bindings install by default, to show what the timers cost, and
    one with the constraint stage run (the Winkler model has no constraint and skips it:
    hopper_mj.physics.model, the same bits);
  - like for like: one step from each of the same recorded states through mujoco.rollout
    (no Python between the steps), bare, with the suction's force at the state given as
    qfrc_applied (no callback: what the suction costs the constraint solver, the floor of
    any callback), with the native callback and dry, and with a C callback that does no work
    (libmujoco's mj_checkPos, which has the callback's signature and only scans qpos: what
    MuJoCo's calling a C callback costs). The issue-17 target is the native row over the
    qfrc_applied row (<= 1.03): printed as the median over interleaved repeats, their
    range, and the ratio of the sums of per-chunk minima;
  - the default recorded run (hopper_mj.simulate's engine, --run-duration-s simulated, one
    core): its set-up (engine.runner.plan: model, bed, start state), its stepping and
    recording (advance) and its finish, the same run's steps by one plain mj_step call
    from the same start (nothing recorded: what recording costs), and the real-time factor
    with and without set-up;
  - batch throughput: N simulations through hopper_mj.engine.batch on 1 and on 2 threads.
Wall-clock medians (and minima) of interleaved repeats; timings are noisy on a shared
machine and nothing here passes or fails.

    .venv/bin/python benchmarks/bench_step.py [--steps 20000] [--repeats 5] [--batch 8]
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import dataclasses
import random
import statistics
import time
from collections.abc import Iterator

import mujoco
import numpy as np
from mujoco import rollout

from hopper_mj.engine.batch import plans_for
from hopper_mj.engine.runner import STATE_SPEC, advance, finish, plan
from hopper_mj.physics import callback, native
from hopper_mj.physics.model import KEYFRAME, build_model
from hopper_mj.physics.params import HopperParams


@contextlib.contextmanager
def _passive(kind: str, model: mujoco.MjModel) -> Iterator[None]:
    """The passive callback of row ``kind``: "none"/"applied" (no callback), "native",
    "dry" (the benchmark-only native callback that evaluates the law and adds nothing),
    "noop" (a C callback with no work: mj_checkPos) or "python"; MuJoCo's profiling timers
    off throughout."""
    if kind in ("native", "python"):
        with callback.installed(model, native=kind == "native"):
            assert callback.active_kind() == kind
            yield
        return
    previous = mujoco.get_mjcb_passive()
    pointer = {"dry": native.dry_passive_pointer(), "noop": _noop_pointer()}.get(kind)
    mujoco.set_mjcb_passive(pointer)
    try:
        with callback.timers_off():
            yield
    finally:
        mujoco.set_mjcb_passive(previous)


def _noop_pointer():
    """libmujoco's mj_checkPos(m, d), the passive callback's signature, as a C callback: it
    scans qpos for values beyond mjMAXVAL and changes nothing in a sane state."""
    return native._libmujoco_handle().mj_checkPos  # the libmujoco the bindings loaded


def time_steps(model: mujoco.MjModel, n: int, kind: str, *, clock: bool = False) -> float:
    """Seconds for n steps from the start keyframe with the callback of ``kind``;
    ``clock``: with the bindings' profiling clock on (bare rows only)."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(KEYFRAME).id)
    with _passive(kind, model):
        slot = native.time_callback_slot()
        saved = slot.value
        if clock:
            slot.value = _CLOCK
        try:
            t0 = time.perf_counter()
            mujoco.mj_step(model, d, nstep=n)
            return time.perf_counter() - t0
        finally:
            slot.value = saved


_CLOCK = native.time_callback_slot().value  # the bindings' clock, read at import


def recorded_states(model: mujoco.MjModel, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(states, ctrl): n full states along a native-callback run of the model (every 5th
    step) and the run's control."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(KEYFRAME).id)
    out = np.empty((n, mujoco.mj_stateSize(model, STATE_SPEC)))
    with callback.installed(model, native=True):
        for i in range(n):
            mujoco.mj_step(model, d, nstep=5)
            mujoco.mj_getState(model, d, out[i], STATE_SPEC)
    return out, d.ctrl.copy()


def suction_forces(model: mujoco.MjModel, states: np.ndarray, ctrl: np.ndarray) -> np.ndarray:
    """The suction's generalized force (native law) at each state, (n, nv): what the
    callback adds at the step's first stage."""
    d = mujoco.MjData(model)
    out = np.empty((len(states), model.nv))
    with _passive("none", model):
        for i, st in enumerate(states):
            mujoco.mj_setState(model, d, st, STATE_SPEC)
            d.ctrl[:] = ctrl
            mujoco.mj_forward(model, d)
            status, out[i] = native.generalized_force(model, d)
            assert status == 1
    return out


def newton_iterations(model: mujoco.MjModel, states: np.ndarray, ctrl: np.ndarray,
                      forces: np.ndarray, kind: str) -> float:
    """Mean Newton iterations of the step's last stage over one step from each state."""
    d = mujoco.MjData(model)
    total = 0
    with _passive(kind, model):
        for i, st in enumerate(states):
            mujoco.mj_setState(model, d, st, STATE_SPEC)
            d.ctrl[:] = ctrl
            d.qfrc_applied[:] = forces[i] if kind == "applied" else 0.0
            mujoco.mj_step(model, d)
            total += int(d.solver_niter[0])
    return total / len(states)


def like_for_like(model: mujoco.MjModel, states: np.ndarray, ctrl: np.ndarray,
                  forces: np.ndarray, kinds: list[str], repeats: int, chunk: int = 200
                  ) -> tuple[dict[str, list[float]], dict[str, float]]:
    """Per repeat, the seconds of one step from every state for each kind (chunks of
    ``chunk`` states, kinds shuffled per chunk so that load changes hit every kind alike),
    and the sum over chunks of each kind's fastest time for that chunk."""
    n = len(states)
    ctl = np.tile(ctrl, (n, 1))[:, None, :]
    ctl_applied = np.concatenate([np.tile(ctrl, (n, 1)), forces], axis=1)[:, None, :]
    spec_applied = int(mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED)
    datas = [mujoco.MjData(model)]
    chunks = [slice(i, min(i + chunk, n)) for i in range(0, n, chunk)]
    per_repeat: dict[str, list[float]] = {k: [] for k in kinds}
    fastest = {k: [np.inf] * len(chunks) for k in kinds}
    rng = random.Random(0)
    with rollout.Rollout(nthread=0) as pool:
        for rep in range(repeats + 1):  # the first round warms up and is not counted
            sums = dict.fromkeys(kinds, 0.0)
            for c, sl in enumerate(chunks):
                order = kinds[:]
                rng.shuffle(order)
                for kind in order:
                    with _passive(kind, model):
                        t0 = time.perf_counter()
                        if kind == "applied":
                            pool.rollout(model, datas, states[sl], ctl_applied[sl],
                                         control_spec=spec_applied, nstep=1)
                        else:
                            pool.rollout(model, datas, states[sl], ctl[sl], nstep=1)
                        sec = time.perf_counter() - t0
                    if rep:
                        sums[kind] += sec
                        fastest[kind][c] = min(fastest[kind][c], sec)
            if rep:
                for kind in kinds:
                    per_repeat[kind].append(sums[kind])
    return per_repeat, {k: float(sum(v)) for k, v in fastest.items()}


def recorded_run(duration_s: float) -> dict[str, float]:
    """Seconds of the default recorded run's set-up (plan), stepping and recording
    (advance, one core) and finish, and of its steps by one plain mj_step call from the
    same start state and control with the native callback ("plain": nothing recorded)."""
    t0 = time.perf_counter()
    p = plan(HopperParams(), duration_s=duration_s, seed=0)
    start, ctrl = p.state.copy(), p.ctrl.copy()
    t1 = time.perf_counter()
    advance([p], nthread=0, native=True)
    t2 = time.perf_counter()
    finish(p)
    t3 = time.perf_counter()
    d = mujoco.MjData(p.model)
    mujoco.mj_setState(p.model, d, start, STATE_SPEC)
    d.ctrl[:] = ctrl
    with callback.installed(p.model, native=True):
        t4 = time.perf_counter()
        mujoco.mj_step(p.model, d, nstep=p.n_steps)
        t5 = time.perf_counter()
    return {"set-up": t1 - t0, "stepping": t2 - t1, "finish": t3 - t2, "plain": t5 - t4,
            "steps": p.n_steps}


def time_batch(n_sims: int, duration_s: float, nthread: int) -> float:
    """Seconds to advance n_sims prepared plans (model building excluded) on nthread."""
    plans = plans_for([dict(duration_s=duration_s, seed=s) for s in range(n_sims)])
    t0 = time.perf_counter()
    advance(plans, nthread=nthread if nthread > 1 else 0, native=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000, help="steps per free run")
    ap.add_argument("--python-steps", type=int, default=2000,
                    help="steps per free run of the Python callback")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--states", type=int, default=4000, help="like-for-like states")
    ap.add_argument("--like-repeats", type=int, default=15)
    ap.add_argument("--run-duration-s", type=float, default=2.0,
                    help="simulated seconds of the recorded run")
    ap.add_argument("--batch", type=int, default=8, help="simulations per batch")
    ap.add_argument("--batch-duration-s", type=float, default=0.2)
    args = ap.parse_args()
    p = HopperParams()
    m = build_model(p)
    dt = m.opt.timestep
    time_steps(m, 1000, "native")  # build/load the library outside the timings
    print(f"model: poppy 5.5 V, joint={p.joint}, RK4, dt={dt:g} s, cutoff={p.cutoff}, "
          f"{p.aero_patches ** 2} patches, suction {p.resolved_suction_model}; native lanes in "
          f"{'AVX2 lanes' if native.simd_path() else 'plain C lanes'}")

    # --- free runs ----------------------------------------------------------------------
    staged = copy.copy(m)  # the same model with MuJoCo's (empty) constraint stage run
    staged.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    local = build_model(dataclasses.replace(p, suction_model="local"))
    rows = {"bare mj_step (no callback)": ("none", args.steps, False, m),
            "mj_step + native C callback": ("native", args.steps, False, m),
            "mj_step + native, the local law": ("native", args.steps, False, local),
            "mj_step + native, dry (no force)": ("dry", args.steps, False, m),
            "mj_step + Python callback": ("python", args.python_steps, False, m),
            "bare, constraint stage not skipped": ("none", args.steps, False, staged),
            "bare, MuJoCo's timers on": ("none", args.steps, True, m)}
    samples: dict[str, list[float]] = {k: [] for k in rows}
    for _ in range(args.repeats):  # interleaved, so load changes hit every row alike
        for name, (kind, n, clock, model) in rows.items():
            samples[name].append(time_steps(model, n, kind, clock=clock) / n)
    med = {k: statistics.median(v) for k, v in samples.items()}
    low = {k: min(v) for k, v in samples.items()}
    bare = "bare mj_step (no callback)"
    print(f"\nfree runs from the keyframe ({args.steps} steps, Python {args.python_steps}), "
          f"median of {args.repeats}; MuJoCo's profiling timers off but in the last row")
    print(f"{'':36s} {'us/step':>9s} {'realtime x':>10s} {'/ bare':>7s} {'min/min':>7s}")
    for name, sec in med.items():
        print(f"{name:36s} {1e6 * sec:9.2f} {dt / sec:10.3f} {sec / med[bare]:7.3f} "
              f"{low[name] / low[bare]:7.3f}")

    # --- like for like ------------------------------------------------------------------
    states, ctrl = recorded_states(m, args.states)
    forces = suction_forces(m, states, ctrl)
    kinds = {"bare mj_step (no callback)": "none", "bare + suction as qfrc_applied": "applied",
             "mj_step + native C callback": "native", "mj_step + native, dry (no force)": "dry",
             "mj_step + C callback with no work": "noop"}
    per_repeat, fastest = like_for_like(m, states, ctrl, forces, list(kinds.values()),
                                        args.like_repeats)
    print(f"\nlike for like: one step from each of {len(states)} states of a suction run "
          f"through mujoco.rollout, {args.like_repeats} interleaved repeats (medians; "
          "'minima': sums of per-chunk minima; last column: mean Newton iterations of the "
          "step's last stage)")
    print(f"{'':36s} {'us/step':>9s} {'/ bare':>7s} {'/ applied':>9s} {'minima':>7s} "
          f"{'range / applied':>16s} {'Newton':>6s}")
    applied = np.array(per_repeat["applied"])
    for name, kind in kinds.items():
        t = np.array(per_repeat[kind])
        r = t / applied
        print(f"{name:36s} {1e6 * np.median(t) / len(states):9.2f} "
              f"{np.median(t / np.array(per_repeat['none'])):7.3f} {np.median(r):9.3f} "
              f"{fastest[kind] / fastest['applied']:7.3f} "
              f"{f'{r.min():.3f}-{r.max():.3f}':>16s} "
              f"{newton_iterations(m, states[:1000], ctrl, forces, kind):6.2f}")
    print("target (issue 17): native / applied <= 1.03")

    # --- the recorded run ---------------------------------------------------------------
    runs = [recorded_run(args.run_duration_s) for _ in range(3)]
    part = {k: statistics.median(r[k] for r in runs) for k in ("set-up", "stepping", "finish")}
    plain = statistics.median(r["plain"] for r in runs)
    steps = runs[0]["steps"]
    total = sum(part.values())
    print(f"\nthe default recorded run (engine.runner plan / advance / finish = "
          f"hopper_mj.simulate), {args.run_duration_s:g} s simulated ({steps} steps), one "
          "core, median of 3:")
    print(f"  set-up (model, bed, start) {part['set-up']:7.3f} s")
    print(f"  stepping and recording     {part['stepping']:7.3f} s  "
          f"({1e6 * part['stepping'] / steps:.2f} us/step, "
          f"{part['stepping'] / plain:.3f} x the same steps unrecorded)")
    print(f"  finish (the Trajectory)    {part['finish']:7.3f} s")
    print(f"  the same steps by one mj_step call, nothing recorded: {plain:.3f} s "
          f"({1e6 * plain / steps:.2f} us/step; the free runs' native row: "
          f"{1e6 * med['mj_step + native C callback']:.2f}, from the keyframe)")
    print(f"  real-time factor: {args.run_duration_s / total:.2f} with set-up, "
          f"{args.run_duration_s / part['stepping']:.2f} stepping only")

    # --- batch --------------------------------------------------------------------------
    one, two = [], []
    for _ in range(args.repeats):  # back-to-back pairs, so each ratio sees one load
        one.append(time_batch(args.batch, args.batch_duration_s, 1))
        two.append(time_batch(args.batch, args.batch_duration_s, 2))
    t1, t2 = statistics.median(one), statistics.median(two)
    pairs = sorted(a / b for a, b in zip(one, two, strict=True))
    sims = args.batch * args.batch_duration_s
    print(f"\nbatch: {args.batch} simulations x {args.batch_duration_s:g} s (recording "
          f"included, model building excluded), {args.repeats} pairs")
    print(f"  1 thread : {t1:7.3f} s  ({sims / t1:6.3f} simulated s per s)")
    print(f"  2 threads: {t2:7.3f} s  ({sims / t2:6.3f} simulated s per s)")
    print(f"  throughput ratio 2 threads / 1 thread: {t1 / t2:.2f} (medians); per pair "
          f"{statistics.median(pairs):.2f} median, {pairs[0]:.2f}-{pairs[-1]:.2f} range")


if __name__ == "__main__":
    main()
