"""Timestep and contact-stiffness convergence of the MuJoCo hopper (a rerunnable table).

``python -m hopper_mj.experiments.convergence [--duration-s 2] [--seeds 3] [--out FILE.md]`` runs
poppy seeds at 5.5 V on the default model's bed contact for every (joint, timestep, bed
shear-wave speed V_s) of :data:`CASES` and
several seeds (the free platform is chaotic: compare statistics, not single runs), and
prints a Markdown table: the Winkler bed's dashpot rate times the timestep, speed (mean +-
sd over seeds), median and max hop height, the most common touchdown interval, pitch RMS,
max penetration of the base centre, max rotor phase error, wall time and whether the row
agrees with the smallest timestep of its joint and bed (:func:`agrees`).
docs/mujoco_model.md quotes its output.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np

from hopper_mj.engine.batch import simulate_many
from hopper_mj.engine.trajectory import attitude_rad
from hopper_mj.io import atomic_write_bytes
from hopper_mj.physics import compliance
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams


def _default_timestep(joint: str, shear_wave_speed_m_s: float) -> float:
    return hm.resolved_timestep_s(HopperParams(joint=joint,
                        bed_shear_wave_speed_m_s=shear_wave_speed_m_s))


_SOFT, _STIFF = compliance.SHEAR_WAVE_SPEED_RANGE_M_S
_DEFAULT = compliance.SHEAR_WAVE_SPEED_M_S
_STEPS_S = {_SOFT: (2e-5, 1e-5), _DEFAULT: (2.9e-5, 2.4e-5, 1.9e-5, 1e-5, 5e-6),
            _STIFF: (1e-5, 6.2e-6, 2.5e-6)}
CASES: tuple[tuple[str, float, float], ...] = tuple(
    (joint, dt, v_s) for joint in ("planar", "free") for v_s, dts in _STEPS_S.items()
    for dt in sorted({_default_timestep(joint, v_s), *dts}, reverse=True))
"""(joint, timestep_s, bed_shear_wave_speed_m_s): the default bed and the soft and stiff ends
of its plausible stiffness (compliance.py), each at the joint's default timestep (the largest
the resolution rules allow) and smaller ones, the last the reference. Where the default is
below the cap, also coarser steps, up to the Winkler bed's stability check (its and the
suction's dashpots' rate x dt < model.RK4_STABILITY_LIMIT): whether the stability rule or
convergence sets it."""
SPEED_RTOL = 0.01  # speed within 1 % of the reference's, or within the seeds' scatter
HOP_RTOL = 0.03  # median hop height within 3 % of the reference's


def agrees(row: dict[str, Any], ref: dict[str, Any]) -> bool:
    """A row converged: speed within SPEED_RTOL of the finest step's or within twice the
    seeds' combined sd, median hop within HOP_RTOL, the same touchdown interval."""
    dv = abs(row["speed_a_omega"] - ref["speed_a_omega"])
    scatter = 2.0 * float(np.hypot(row["speed_sd"], ref["speed_sd"]))
    return bool(dv <= max(SPEED_RTOL * abs(ref["speed_a_omega"]), scatter)
                and abs(row["median_hop_a"] - ref["median_hop_a"])
                <= HOP_RTOL * ref["median_hop_a"]
                and row["touchdown_interval"] == ref["touchdown_interval"])


def verdicts(rows: list[dict[str, Any]]) -> list[bool]:
    """Per row, :func:`agrees` with the smallest timestep of its joint and bed."""
    def key(r: dict[str, Any]) -> tuple[str, float]:
        return r["joint"], r["v_s_m_s"]

    ref: dict[tuple[str, float], dict[str, Any]] = {}
    for r in rows:
        if key(r) not in ref or r["dt_s"] < ref[key(r)]["dt_s"]:
            ref[key(r)] = r
    return [agrees(r, ref[key(r)]) for r in rows]


def run_case(joint: str, timestep_s: float, v_s_m_s: float, *, duration_s: float,
             seeds: int) -> dict[str, Any]:
    """One row: the case run for ``seeds`` seeds on threads, reduced to statistics."""
    t0 = time.perf_counter()
    trajs = simulate_many([dict(substrate="poppy", voltage_v=5.5, joint=joint,
                                timestep_s=timestep_s, bed_shear_wave_speed_m_s=v_s_m_s,
                                duration_s=duration_s, seed=s) for s in range(seeds)])
    wall = time.perf_counter() - t0
    _, bed_rate = hm.decay_rates_1_s(hm.build_model(trajs[0].params))
    mets = [t.metrics() for t in trajs]
    speeds = [m["speed_a_omega"] for m in mets]
    late = [t.tau > 2 * np.pi * 10 for t in trajs]
    pitch = [float(np.sqrt(np.mean(attitude_rad(t.quat[k])[1] ** 2))) for t, k in zip(trajs, late,
                                                                                 strict=True)]
    return {
        "joint": joint, "dt_s": timestep_s, "v_s_m_s": v_s_m_s,
        "contact": HopperParams(bed_shear_wave_speed_m_s=v_s_m_s).resolved_contact,
        "bed_rate_x_dt": bed_rate * timestep_s,
        "speed_a_omega": statistics.mean(speeds),
        "speed_sd": statistics.stdev(speeds) if len(speeds) > 1 else 0.0,
        "speed_cm_s": statistics.mean(m["speed_cm_s"] for m in mets),
        "median_hop_a": statistics.median(m["median_hop_height_a"] for m in mets),
        "max_hop_a": max(m["max_hop_height_a"] for m in mets),
        "touchdown_interval": statistics.mode(m["touchdown_interval"] for m in mets),
        "pitch_rms_rad": statistics.mean(pitch),
        "max_penetration_um": 1e6 * max(m.get("max_penetration_m", 0.0) for m in mets),
        "max_phase_error_rad": max(t.stats["max_phase_error_rad"] for t in trajs),
        "wall_s": wall,
    }


def markdown(rows: list[dict[str, Any]], *, duration_s: float, seeds: int,
             command: str = "python -m hopper_mj.experiments.convergence") -> str:
    head = (f"# Timestep and contact convergence\n\nGenerated by `{command}`; the reading is "
            "in docs/mujoco_model.md.\n\n"
            f"Poppy seeds, 5.5 V, {duration_s:g} s ({duration_s * 285:.0f} periods), seeds "
            f"0-{seeds - 1}; metrics after 10 periods; speed mean +- sd over seeds. A row agrees "
            "with its joint's and bed's smallest timestep when the speed is within "
            f"{SPEED_RTOL:.0%} of it or within twice the seeds' combined sd, the median hop "
            f"within {HOP_RTOL:.0%}, and the touchdown interval the same.\n\n"
            "| joint | dt (s) | V_s (m/s) | contact | bed rate x dt | speed (A omega) "
            "| speed (cm/s) | median hop (A) | max hop (A) | touchdown interval "
            "| pitch RMS (rad) | max penetration (um) | max phase error (rad) | wall (s) "
            "| agrees with the smallest dt |\n"
            + "|---" * 15 + "|\n")
    lines = [
        f"| {r['joint']} | {r['dt_s']:g} | {r['v_s_m_s']:g} | {r['contact']} | "
        f"{r['bed_rate_x_dt']:.2f} | {r['speed_a_omega']:.3f} +- "
        f"{r['speed_sd']:.3f} | {r['speed_cm_s']:.1f} | {r['median_hop_a']:.2f} | "
        f"{r['max_hop_a']:.1f} | {r['touchdown_interval']} | {r['pitch_rms_rad']:.3f} | "
        f"{r['max_penetration_um']:.1f} | {r['max_phase_error_rad']:.1e} | {r['wall_s']:.1f} | "
        f"{'yes' if ok else '**no**'} |"
        for r, ok in zip(rows, verdicts(rows), strict=True)
    ]
    return head + "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=2.0)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", help="also write the table to this Markdown file")
    args = ap.parse_args(argv)
    rows = []
    for joint, dt, v_s in CASES:
        rows.append(run_case(joint, dt, v_s, duration_s=args.duration_s, seeds=args.seeds))
        print(f"  {joint} dt={dt:g} V_s={v_s:g}: {rows[-1]['speed_a_omega']:.3f} A omega",
              flush=True)
    command = "python -m hopper_mj.experiments.convergence" + (
        f" --out {args.out}" if args.out else "")
    text = markdown(rows, duration_s=args.duration_s, seeds=args.seeds, command=command)
    print(text)
    if args.out:
        atomic_write_bytes(args.out, text.encode())


if __name__ == "__main__":
    main()
