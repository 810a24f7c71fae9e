"""Steps per second and real-time factor of the hopper on the plane bed.

Prints, for the default model (poppy seeds, 5.5 V, free joint): the bare MuJoCo step (no
callback: the floor), the step with the Python suction callback installed, and the full
recorded run (hopper_mj.simulate: callback + per-step contact check + sampling), with
their ratios. Timings are wall-clock medians of a few repeats and are noisy on a shared
machine; nothing here passes or fails.

    .venv/bin/python benchmarks/bench_step.py [--steps 20000] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco

from hopper_mj import aero, simulate
from hopper_mj.model import KEYFRAME, build_model
from hopper_mj.params import HopperParams


def time_steps(model: mujoco.MjModel, n: int, *, callback: bool) -> float:
    """Seconds for n steps from the start keyframe (median-of-one; caller repeats)."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(KEYFRAME).id)
    if callback:
        with aero.installed(model):
            t0 = time.perf_counter()
            mujoco.mj_step(model, d, nstep=n)
            return time.perf_counter() - t0
    t0 = time.perf_counter()
    mujoco.mj_step(model, d, nstep=n)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    p = HopperParams()
    m = build_model(p)
    dt = m.opt.timestep
    rows = {}
    for name, cb in (("bare mj_step", False), ("mj_step + Python suction callback", True)):
        rows[name] = statistics.median(time_steps(m, args.steps, callback=cb)
                                       for _ in range(args.repeats))
    dur = args.steps * dt
    runs = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        simulate(duration_s=dur, seed=0)
        runs.append(time.perf_counter() - t0)
    rows["hopper_mj.simulate (recorded run)"] = statistics.median(runs)
    bare = rows["bare mj_step"]
    print(f"model: poppy 5.5 V, joint={p.joint}, dt={dt:g} s, {args.steps} steps "
          f"({dur:g} s simulated), {p.aero_patches ** 2} patches")
    print(f"{'':38s} {'us/step':>9s} {'steps/s':>10s} {'realtime x':>10s} {'/ bare':>7s}")
    for name, sec in rows.items():
        us = 1e6 * sec / args.steps
        print(f"{name:38s} {us:9.2f} {args.steps / sec:10.0f} {dur / sec:10.4f} "
              f"{sec / bare:7.2f}")


if __name__ == "__main__":
    main()
