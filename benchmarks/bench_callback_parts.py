"""What each part of the native suction callback costs a call, against what 1.03 x allows.

The issue-17 target is the step with the native callback at most 1.03 x the step given the
same force as ``qfrc_applied``. RK4 calls the callback 4 times a step, so the callback may
cost 0.0075 x that step a call, its call included. This script prints, in one process, for
the default model (poppy seeds, 5.5 V, free joint, 8 x 8 suction patches, the Winkler
bed's 8 x 8 points on the plane):
  - that budget, from the like-for-like step of bench_step.py (``mujoco.rollout``, one step
    from each recorded state, bare with ``qfrc_applied`` against the native callback), and
    the callback's measured cost a call in the step;
  - with hot caches (each part called ``--calls`` times at one state on the bed, in a C
    loop: benchmarks/callback_parts.c, which includes the law's source and is compiled with
    the library's flags), the cost of each part a call, as ns and as a share of the budget:
    an indirect call that does no work, the law's lookup, the body's velocity, the plane
    path's lane sums, the bed's points, the J^T product, wrench() and the callback's whole
    work, at the recorded state with the most points bearing on the bed, and each
    as a share of the whole work there;
  - how often the bed's points are evaluated (the share of the recorded states where their
    extent reaches the bed, and how many points bear there), and so what the bed's points
    and the callback's whole hot work cost a call on average against the budget and against
    the callback's measured cost in the step;
  - the same for an alternative lane-sums kernel that is not used (the grid moment form:
    on a k x k grid, k a multiple of 4, the force and torque from six cutoff-weighted
    moments of the patch positions), with its largest difference from the kernel over
    states recorded on the suction alone (contact="soft": the grid form has no bed).
Minima and medians over interleaved repeats; nothing here passes or fails.

    .venv/bin/python benchmarks/bench_callback_parts.py [--calls 2000000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import ctypes
import statistics
from pathlib import Path

import mujoco
import numpy as np
from bench_step import like_for_like, recorded_states, suction_forces

from hopper_core.cbuild import build_shared
from hopper_mj.engine.runner import STATE_SPEC
from hopper_mj.physics import model as hm
from hopper_mj.physics import native
from hopper_mj.physics.model import build_model
from hopper_mj.physics.params import HopperParams

SOURCE = Path(__file__).with_name("callback_parts.c")
TARGET = 1.03
CALLS_PER_STEP = 4  # RK4's stages
PARTS = {0: "indirect call, no work", 1: "law lookup (law_params)",
         2: "body velocity", 3: "lane sums (plane_sums, the kernel)",
         4: "J^T product (apply_wrench)", 5: "wrench() = lookup + velocity + sums",
         6: "the callback's work (hopper_aero_qfrc)",
         7: "grid moment form, in place of the lane sums",
         8: "the bed's points (add_bed_forces)"}


def harness() -> ctypes.CDLL:
    """The compiled callback_parts.c (cached like the library, by hopper_core.cbuild)."""
    path = build_shared(
        SOURCE, name=f"hopper_bench_parts_mj{mujoco.mj_version()}",
        extra_args=[f"-I{native.LAW_SOURCE.parent}", *native.compile_args()],
        depends=[native.LAW_SOURCE], key=mujoco.__version__)
    h = ctypes.CDLL(str(path))
    h.hopper_bench_part.restype = ctypes.c_double
    h.hopper_bench_part.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int,
                                    ctypes.c_long]
    h.hopper_bench_bed_points.restype = ctypes.c_int
    h.hopper_bench_bed_points.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
    h.hopper_bench_grid_wrench.restype = ctypes.c_int
    h.hopper_bench_grid_wrench.argtypes = [ctypes.c_void_p, ctypes.c_void_p,
                                           ctypes.POINTER(ctypes.c_double)]
    return h


def grid_difference(h: ctypes.CDLL, m: mujoco.MjModel, states: np.ndarray) -> float:
    """Largest |grid form - kernel| over the states, per component relative to the largest
    |component| of the kernel's (force, torque) at that state; nan where it does not apply."""
    d = mujoco.MjData(m)
    out = (ctypes.c_double * 6)()
    worst = 0.0
    for st in states:
        mujoco.mj_setState(m, d, st, STATE_SPEC)
        mujoco.mj_forward(m, d)
        status, force, torque = native.wrench(m, d)
        if status != 1 or not h.hopper_bench_grid_wrench(m._address, d._address, out):
            return float("nan")
        want = np.concatenate([force, torque])
        got = np.frombuffer(out, dtype=np.float64)
        for sl in (slice(0, 3), slice(3, 6)):  # force and torque each on its own scale
            scale = np.abs(want[sl]).max()
            if scale > 0:
                worst = max(worst, float(np.abs(got[sl] - want[sl]).max() / scale))
    return worst


def bed_points(h: ctypes.CDLL, m: mujoco.MjModel, states: np.ndarray) -> np.ndarray:
    """Per state: -1 where the bed's points are skipped by their extent, else how many bear
    (``hopper_bench_bed_points``, add_bed_forces' own tests)."""
    d = mujoco.MjData(m)
    out = np.empty(len(states), dtype=int)
    for i, st in enumerate(states):
        mujoco.mj_setState(m, d, st, STATE_SPEC)
        mujoco.mj_forward(m, d)
        out[i] = h.hopper_bench_bed_points(m._address, d._address)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=2_000_000, help="calls per timing")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--states", type=int, default=4000, help="like-for-like states")
    ap.add_argument("--like-repeats", type=int, default=15)
    args = ap.parse_args()
    for name in ("calls", "repeats", "states", "like_repeats"):
        if getattr(args, name) < 1:
            ap.error(f"--{name.replace('_', '-')}={getattr(args, name)}: must be at least 1")

    # the local law's parts (the plane path) and the Winkler bed; the default model's suction
    # is the pressure field, whose cost bench_step.py prints
    p = HopperParams(suction_model="local", aero_patches=8)
    m = build_model(p)
    h = harness()
    states, ctrl = recorded_states(m, args.states)
    points = bed_points(h, m, states)
    forces = suction_forces(m, states, ctrl)
    per_repeat, _ = like_for_like(m, states, ctrl, forces, ["applied", "native", "noop"],
                                  args.like_repeats)
    step = {k: float(np.median(v)) / len(states) for k, v in per_repeat.items()}
    budget = (TARGET - 1.0) * step["applied"] / CALLS_PER_STEP
    print(f"model: poppy 5.5 V, free joint, RK4, dt={hm.resolved_timestep_s(p):g} s, "
          f"{p.aero_patches ** 2} patches, the Winkler bed's {p.winkler_points ** 2} points, "
          "plane path in "
          f"{'AVX2 lanes' if native.simd_path() else 'plain C lanes'}")
    print(f"\nlike for like ({len(states)} states, {args.like_repeats} repeats, medians): step "
          f"with qfrc_applied {1e6 * step['applied']:.2f} us, with the native callback "
          f"{1e6 * step['native']:.2f} us ({step['native'] / step['applied']:.3f} x), with a "
          f"C callback that does no work {1e6 * step['noop']:.2f} us "
          f"({step['noop'] / step['applied']:.3f} x)")
    in_step = (step["native"] - step["applied"]) / CALLS_PER_STEP
    print(f"budget a call at {TARGET} x: {1e9 * budget:.1f} ns; the native callback costs "
          f"{1e9 * in_step:.1f} ns a call in the step ({in_step / budget:.2f} x the budget)")

    d = mujoco.MjData(m)  # the state with the most points bearing on the bed
    mujoco.mj_setState(m, d, states[int(np.argmax(points))], STATE_SPEC)
    mujoco.mj_forward(m, d)
    samples: dict[int, list[float]] = {k: [] for k in PARTS}
    for _ in range(args.repeats):  # interleaved, so load changes hit every part alike
        for k in PARTS:
            samples[k].append(h.hopper_bench_part(m._address, d._address, k, args.calls))
    print(f"\nhot caches, {args.calls} calls at one state, {args.repeats} interleaved repeats "
          "(last column: share of the callback's whole work, minima; the ratio holds when the "
          "host's speed changes between the two sections, the ns do not)")
    print(f"{'':46s} {'ns (min)':>9s} {'median':>7s} {'/ budget':>8s} {'share':>6s}")
    whole = min(samples[6])
    for k, name in PARTS.items():
        if min(samples[k]) < 0:
            print(f"{name:46s} {'n/a (not on this model or machine)':>26s}")
            continue
        low, med = 1e9 * min(samples[k]), 1e9 * statistics.median(samples[k])
        print(f"{name:46s} {low:9.1f} {med:7.1f} {low / (1e9 * budget):8.2f} "
              f"{min(samples[k]) / whole:6.2f}")
    reach = points >= 0
    mean_bearing = points[reach].mean() if reach.any() else 0.0
    print(f"\nthe bed's points are evaluated at {100 * reach.mean():.1f} % of the {len(states)} "
          f"states (extent within 1 nm of the bed), {mean_bearing:.1f} of "
          f"{p.winkler_points ** 2} bearing there on average, {points.max()} at most (the "
          "state timed above)")
    bed = min(samples[8]) * reach.mean()
    print(f"the bed's points at that state's hot cost times that share (an upper bound: fewer "
          f"bear elsewhere): {1e9 * bed:.1f} ns a call on average, {bed / budget:.2f} x the "
          "budget")
    average = whole - min(samples[8]) + bed  # the work but the bed, every call, plus the bed
    print(f"the callback's hot work on average so: {1e9 * average:.1f} ns a call "
          f"({average / budget:.2f} x the budget; {in_step / average:.2f} x that in the step); "
          f"of it the lane sums {min(samples[3]) / budget:.2f} x and the bed's points "
          f"{bed / budget:.2f} x the budget")

    m_soft = build_model(HopperParams(contact="soft"))  # the suction alone: the grid form's law
    soft_states, _ = recorded_states(m_soft, min(args.states, 1000))
    print(f"\ngrid moment form against the kernel over {len(soft_states)} states on the "
          f"suction alone: largest difference {grid_difference(h, m_soft, soft_states):.1e} "
          "of the largest component")


if __name__ == "__main__":
    main()
