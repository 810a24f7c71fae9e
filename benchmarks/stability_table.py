"""Does the free platform stay flat whatever the bed's stiffness? (issue 12's target)

    .venv/bin/python benchmarks/stability_table.py [--duration-s 2] [--seeds 3]
        [--set KEY=VALUE ...]

Poppy seeds at 5.5 V on the plane bed, free joint, the default model (or it with --set
overrides; ``--set contact=soft`` gives MuJoCo's soft contact with Lysmer's solref), at the
bed shear-wave speeds of the plausible range (hopper_mj.physics.compliance: its soft end, the
default, its stiff end) and at the V_s whose Lysmer solref time constant is 2.5e-5 s, issue
12's stiffest (the model's own timestep rule for each), three seeds each on threads. Prints
per V_s the pitch and roll RMS and maximum (deg, after the transient of 10 rad, 1.6 motor
periods), whether any seed tumbled (|pitch| or |roll| > 30 deg), the speed (cm/s) and the
median hop (A). The target: pitch RMS below 1 deg and no tumbling at every row.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time

import numpy as np

from hopper_mj import config
from hopper_mj.engine.batch import simulate_many
from hopper_mj.engine.runner import SIMULATE_KEYS, split_kwargs
from hopper_mj.engine.trajectory import TRANSIENT_TAU
from hopper_mj.experiments.studies import attitude_deg
from hopper_mj.io import atomic_write_bytes
from hopper_mj.physics import compliance
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

TUMBLE_DEG = 30.0


def params_of(overrides: dict) -> HopperParams:
    """The model's parameters with the overrides that are parameters (not run options)."""
    return HopperParams(**split_kwargs(overrides)[0])


STIFF_TIMECONST_S = 2.5e-5  # issue 12's stiffest bed contact time constant


def shear_wave_speeds_m_s(base: HopperParams) -> list[float]:
    """The plausible V_s's ends and centre, and the V_s whose Lysmer solref time constant is
    STIFF_TIMECONST_S (it goes as 1 / V_s)."""
    lo, hi = compliance.SHEAR_WAVE_SPEED_RANGE_M_S
    v = base.bed_shear_wave_speed_m_s
    stiff = round(v * base.bed_contact.timeconst_s / STIFF_TIMECONST_S, 1)
    return sorted({lo, v, hi, stiff})


def rows(overrides: dict, duration_s: float, seeds: int) -> list[dict]:
    out = []
    base = params_of(overrides)
    for v_s in shear_wave_speeds_m_s(base):
        p = dataclasses.replace(base, bed_shear_wave_speed_m_s=v_s)
        cfgs = [dict(substrate="poppy", voltage_v=5.5, **overrides, bed_shear_wave_speed_m_s=v_s,
                     duration_s=duration_s, seed=s) for s in range(seeds)]
        t0 = time.perf_counter()
        trajs = simulate_many(cfgs)
        wall = time.perf_counter() - t0
        pitch_rms, pitch_max, roll_max, speed, hop = [], [], [], [], []
        for t in trajs:
            late = t.tau > TRANSIENT_TAU
            roll, pitch, _ = attitude_deg(t.quat[late])
            pitch_rms.append(float(np.sqrt(np.mean(pitch**2))))
            pitch_max.append(float(np.abs(pitch).max()))
            roll_max.append(float(np.abs(roll).max()))
            m = t.metrics()
            speed.append(m["speed_cm_s"])
            hop.append(m["median_hop_height_a"])
        out.append({"v_s_m_s": v_s, "timeconst_s": p.bed_contact.timeconst_s,
                    "timestep_s": hm.resolved_timestep_s(p), "pitch_rms_deg": pitch_rms,
                    "pitch_max_deg": pitch_max, "roll_max_deg": roll_max,
                    "tumbled": sum(max(p, r) > TUMBLE_DEG for p, r in zip(pitch_max, roll_max,
                                                                         strict=True)),
                    "speed_cm_s": speed, "median_hop_a": hop, "wall_s": wall})
    return out


def _fmt(v: list, f: str = ".2f") -> str:
    return " / ".join(format(x, f) for x in v)


def table(overrides: dict, duration_s: float, seeds: int) -> str:
    """One Markdown table (its heading line says what was run)."""
    base = params_of(overrides)
    lines = [f"Poppy seeds, 5.5 V, free joint, {duration_s:g} s x {seeds} seeds; overrides: "
             f"{overrides or 'none'}; contact {base.resolved_contact!r}, dampratio "
             f"{base.bed_contact.dampratio:.3g}",
             "", "| V_s (m/s) | Lysmer timeconst (s) | dt (s) | pitch RMS (deg) per seed | max "
             "pitch (deg) | max roll (deg) | tumbled | speed (cm/s) | median hop (A) | target |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows(overrides, duration_s, seeds):
        ok = r["tumbled"] == 0 and max(r["pitch_rms_deg"]) < 1.0
        lines.append(f"| {r['v_s_m_s']:g} | {r['timeconst_s']:.3g} | {r['timestep_s']:g} | "
                     f"{_fmt(r['pitch_rms_deg'])} | {_fmt(r['pitch_max_deg'], '.1f')} | "
                     f"{_fmt(r['roll_max_deg'], '.1f')} | {r['tumbled']} | "
                     f"{_fmt(r['speed_cm_s'], '.1f')} | {_fmt(r['median_hop_a'])} | "
                     f"{'met' if ok else 'NOT met'} |")
        print(lines[-1], flush=True)
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=2.0)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--compare-soft", action="store_true",
                    help="also MuJoCo's soft contact with Lysmer's solref (what Winkler replaced)")
    ap.add_argument("--compare-exp", action="store_true",
                    help="also the paper's exp(-z/0.4) cutoff (what the squeeze film replaced)")
    ap.add_argument("--out", help="also write the tables to this Markdown file")
    args = ap.parse_args()
    overrides = config.parse_assignments(args.set, allowed=SIMULATE_KEYS)
    cases = ([overrides] + ([{**overrides, "contact": "soft"}] if args.compare_soft else [])
             + ([{**overrides, "cutoff": "exp", "h_m": 0.4}] if args.compare_exp else []))
    command = "python benchmarks/stability_table.py " + " ".join(sys.argv[1:])
    text = (f"# Does the free platform stay flat whatever the bed's stiffness?\n\nGenerated by "
            f"`{command.strip()}`; the reading is in models/README.md (the suction) and "
            "docs/validation_reading.md.\n\n")
    text += "\n".join(table(c, args.duration_s, args.seeds) for c in cases)
    if args.out:
        atomic_write_bytes(args.out, text.encode())
    else:
        print(text)


if __name__ == "__main__":
    main()
