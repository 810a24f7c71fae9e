"""What the trials of benchmarks/ share: their command line, the gait of a per-step record,
and writing their table."""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from hopper_core.metrics import gait_stretches
from hopper_mj.engine.trajectory import TRANSIENT_TAU
from hopper_mj.experiments.observe import BED_HEIGHT_A
from hopper_mj.io import atomic_write_bytes
from hopper_mj.physics.params import LOCAL_LAW_MODEL

# The model these trials ran on: MuJoCo's soft bed contact (contact="soft") with the alpha_x
# fitted on it, and the suction on 4 x 4 patches; the model's own is now the Winkler bed with
# alpha_x refitted to 0 and 8 x 8 patches.
SOFT_CONTACT = {"contact": "soft", "alpha_x": 0.022, "aero_patches": 4,
                "suction_model": "local"}
# The model the Winkler-bed trials ran on (the local suction law); the model's own suction is
# now the pressure field (hopper_mj.physics.pressure_field) with alpha_x refitted on it.
LOCAL_LAW = LOCAL_LAW_MODEL
MIN_DURATION_S = 0.1  # a few tens of periods after the transient (10 rad, 1.6 periods)


def parse_args(doc: str, argv: list[str] | None,
               flags: dict[str, str] | None = None) -> argparse.Namespace:
    """--duration-s (default 2 s, above MIN_DURATION_S), --out and the trial's own on/off
    ``flags`` (name: help), the first line of ``doc`` as the description."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=2.0)
    ap.add_argument("--out", help="also write the table to this Markdown file")
    for name, text in (flags or {}).items():
        ap.add_argument(name, action="store_true", help=text)
    args = ap.parse_args(argv)
    if not args.duration_s > MIN_DURATION_S:
        ap.error(f"--duration-s {args.duration_s:g}: give a duration above {MIN_DURATION_S:g} s "
                 "(the gait is measured after a transient of 10 rad, 1.6 motor periods)")
    return args


def step_gait(tau: np.ndarray, gap_a: np.ndarray, x_m: np.ndarray, pitch_rad: np.ndarray,
              contact: np.ndarray, omega_rad_s: float) -> dict[str, Any]:
    """Speed (cm/s), gait_stretches and tilt amplitude (deg) of a record taken every step;
    events from the contact's presence, so runs can differ by a period from the recorder's."""
    takeoffs = tau[1:][contact[:-1] & ~contact[1:]]
    touchdowns = tau[1:][~contact[:-1] & contact[1:]]
    late = tau > TRANSIENT_TAU
    return {"speed_cm_s": 100.0 * float(np.polyfit(tau[late] / omega_rad_s, x_m[late], 1)[0]),
            **gait_stretches(tau, np.maximum(gap_a, 0.0), takeoffs, touchdowns,
                             within_a=BED_HEIGHT_A),
            "tilt_deg": math.degrees(math.sqrt(2.0 * np.mean(pitch_rad[late] ** 2)))}


def command_line(script: str, out: str | None, *flags: str) -> str:
    """The command a trial's document names: ``python benchmarks/<script>.py [FLAGS]
    [--out OUT]``."""
    return " ".join((f"python benchmarks/{script}.py", *flags)) + (f" --out {out}" if out
                                                                   else "")


def finish(text: str, out: str | None) -> None:
    """Print the table and, with ``out``, write it (atomically)."""
    print(text)
    if out:
        atomic_write_bytes(out, text.encode())


def run_parallel(run: Callable[[Any], dict[str, Any]], cases: Sequence[tuple[Any, ...]]
                 ) -> list[dict[str, Any]]:
    """``run`` over ``cases`` (each a tuple ending in the duration), two at a time (one per
    core), in order, printing each case's scalars, one-period run and tilt as it comes."""
    t0 = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(max_workers=2) as pool:
        for case, r in zip(cases, pool.map(run, cases), strict=True):
            rows.append(r)
            shown = tuple(c for c in case[:-1] if isinstance(c, (str, int, float)))
            print(f"  {shown}: {r['period1_periods']} one-period, tilt {r['tilt_deg']:.2f} "
                  f"deg, {time.perf_counter() - t0:.0f} s", flush=True)
    return rows


# the gait's columns in the trials' per-seed tables: (key, format)
GAIT_COLUMNS = (("speed_cm_s", ".1f"), ("period1_periods", "d"), ("period1_max_apex_a", ".2f"),
                ("period2_periods", "d"), ("hops_per_period", ".2f"), ("tilt_deg", ".2f"))


def per_seed_cells(runs: Sequence[dict[str, Any]],
                   columns: Sequence[tuple[str, str]] = GAIT_COLUMNS) -> str:
    """Table cells, one per column, each the runs' values separated by /."""
    return " | ".join("/".join(format(r[key], f) for r in runs) for key, f in columns)
