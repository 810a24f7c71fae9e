"""Heightfield model building against the previous path, step cost on heightfield beds
against the plane bed, and the wall time of a 2 s run.

Prints first, per substrate, the time to build a heightfield model (build_model, default
"envelope" contact) the current way (the elevations as in-memory hfield files kept with
the bed's cached layers and compiled from a kept MjVfs, 2 x 2 stand-ins in the trial
compiles, the envelope kept with the layers) and the previous way (``MjsHField.userdata``
from a Python list, the trial compiles on the full hfields, the elevations normalised and
the envelope recomputed), in the same process, interleaved: with the bed's layers already
generated (what a sweep point pays after the first), from scratch, and for a sweep of
--points points on one bed that differ in the voltage; and the ratios. Then
(unless --build-only), per substrate and contact representation (``base_contact``:
"envelope" and "spheres"): the bed's size and generation time, the median cost of
mj_step (native suction callback) while the platform hops at 5.5 V, its ratio to the
plane bed in the same process, and the wall time of a full ``hopper_mj.simulate`` run
(model building included). Measures and prints; never passes or fails on time (the
machine is shared; numbers are noisy).

    .venv/bin/python benchmarks/bench_heightfield.py [--build-only] [--steps 5000] [--run-s 2.0]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import statistics
import time
from collections.abc import Iterator
from unittest import mock

import mujoco
import numpy as np

from hopper_mj.engine.runner import simulate
from hopper_mj.errors import LeftTheBed
from hopper_mj.experiments.demo import bed_for_run
from hopper_mj.physics import bed as hbed
from hopper_mj.physics import callback
from hopper_mj.physics import model as hm
from hopper_mj.physics.model import build_model
from hopper_mj.physics.params import HopperParams


def step_cost_us(p: HopperParams, steps: int, repeats: int = 3) -> float:
    """Median us per mj_step after 0.1 s of hopping (past the landing transient)."""
    m = build_model(p)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    out = []
    with callback.installed(m, native=True):
        mujoco.mj_step(m, d, nstep=int(0.1 / m.opt.timestep))
        for _ in range(repeats):
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, nstep=steps)
            out.append(1e6 * (time.perf_counter() - t0) / steps)
    return statistics.median(out)


def _userdata(spec: mujoco.MjSpec, hfield: mujoco.MjsHField, blob: bytes) -> None:
    """The previous way: the elevations of an hfield file as userdata, from a Python list."""
    hfield.nrow, hfield.ncol = (int(v) for v in np.frombuffer(blob, dtype=np.int32, count=2))
    hfield.userdata = np.frombuffer(blob, dtype=np.float32, offset=8).tolist()


@contextlib.contextmanager
def previous_path() -> Iterator[None]:
    """Build models the previous way for the block (userdata lists of elevations normalised
    anew, full trial compiles, no kept envelope)."""
    original_contact = hm.contact_elevation

    def fresh_envelope(p: HopperParams, layers: hbed.BedLayers) -> np.ndarray | None:
        layers.envelopes.clear()
        return original_contact(p, layers)

    patches = ((hbed, "hfield_file", hbed.make_hfield_file),  # not kept with the bed
               (hbed, "attach_hfield_file", _userdata),
               (hbed, "stand_in_hfields", lambda spec: contextlib.nullcontext()),
               (hm, "contact_elevation", fresh_envelope))  # the builder's own name for it
    with contextlib.ExitStack() as stack:
        for obj, name, value in patches:
            stack.enter_context(mock.patch.object(obj, name, value))
        yield


def _build_s(p: HopperParams, *, cold: bool, old: bool) -> float:
    if cold:
        hbed._bed_cache.clear()
    with previous_path() if old else contextlib.nullcontext():
        t0 = time.perf_counter()
        build_model(p)
        return time.perf_counter() - t0


def build_costs(substrate: str, repeats: int, points: int) -> None:
    """Print the build times and ratios (previous / current) of ``substrate``."""
    p = HopperParams(substrate=substrate, voltage_v=5.5, bed="heightfield")
    sweep = [dataclasses.replace(p, voltage_v=v)
             for v in np.linspace(3.0, 5.5, points).round(3)]
    rows: dict[str, dict[str, list[float]]] = {}
    for _ in range(repeats):  # interleaved: load changes hit both paths alike
        for old in (False, True):
            path = "previous" if old else "current"
            r = rows.setdefault(path, {"cached": [], "cold": [], "sweep": []})
            _build_s(p, cold=False, old=old)  # the layers generated (and warm)
            r["cached"].append(_build_s(p, cold=False, old=old))
            r["cold"].append(_build_s(p, cold=True, old=old))
            hbed._bed_cache.clear()
            r["sweep"].append(sum(_build_s(q, cold=False, old=old) for q in sweep))
    med = {k: {c: statistics.median(v) for c, v in r.items()} for k, r in rows.items()}
    for case, what in (("cached", "bed layers generated"), ("cold", "from scratch"),
                       ("sweep", f"sweep of {points} points on one bed")):
        a, b = med["current"][case], med["previous"][case]
        ratios = sorted(o / n for o, n in zip(rows["previous"][case], rows["current"][case],
                                              strict=True))
        print(f"  {substrate:9s} {what:32s} current {a:6.3f} s  previous {b:6.3f} s  "
              f"previous / current {b / a:5.2f} (pairs {ratios[0]:.2f}-{ratios[-1]:.2f})",
              flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--run-s", type=float, default=2.0)
    ap.add_argument("--substrates", nargs="*", default=["poppy", "cornmeal", "millet"])
    ap.add_argument("--contacts", nargs="*", default=["envelope", "spheres"])
    ap.add_argument("--build-only", action="store_true", help="the model-build section only")
    ap.add_argument("--build-repeats", type=int, default=3)
    ap.add_argument("--points", type=int, default=4, help="points of the build sweep")
    args = ap.parse_args()
    print(f"model build, median of {args.build_repeats} interleaved repeats (default "
          "envelope contact, 0.7 x 0.1 m bed):")
    for sub in args.substrates:
        build_costs(sub, args.build_repeats, args.points)
    if args.build_only:
        return
    plane = step_cost_us(HopperParams(voltage_v=5.5), args.steps)
    n = HopperParams().aero_patches
    print(f"plane bed: {plane:.1f} us/step (box base, {n} x {n} suction patches)")
    print(f"{'substrate':10s} {'contact':9s} {'grid':>12s} {'cell mm':>8s} {'gen s':>6s} "
          f"{'us/step':>8s} {'/ plane':>7s} {args.run_s:g} s run wall s")
    for sub in args.substrates:
        for contact in args.contacts:
            p = HopperParams(substrate=sub, voltage_v=5.5, bed="heightfield",
                             base_contact=contact)
            t0 = time.perf_counter()
            grid, _ = hbed.generate_elevation(p)
            gen = time.perf_counter() - t0
            cost = step_cost_us(p, args.steps)
            t0 = time.perf_counter()
            note = ""
            try:
                simulate(substrate=sub, voltage_v=5.5, bed="heightfield", base_contact=contact,
                         duration_s=args.run_s, seed=0, **bed_for_run(args.run_s))
            except LeftTheBed as exc:  # "spheres" tips and wanders: the wall time until then
                note = f" (left the bed at {exc.time_s:.2f} s)"
            wall = time.perf_counter() - t0
            print(f"{sub:10s} {contact:9s} {grid.nrow:5d}x{grid.ncol:<6d} "
                  f"{1e3 * grid.cell_m:8.3f} {gen:6.2f} {cost:8.1f} {cost / plane:7.2f} "
                  f"{wall:8.1f}{note}", flush=True)
    t0 = time.perf_counter()
    simulate(substrate="poppy", voltage_v=5.5, duration_s=args.run_s, seed=0)
    print(f"plane {args.run_s:g} s run: {time.perf_counter() - t0:.1f} s wall")


if __name__ == "__main__":
    main()
