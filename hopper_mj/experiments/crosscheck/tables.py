"""The cross-check report's Markdown tables, computed from stored rows."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from hopper_mj.experiments.crosscheck.design import GEOMETRY_SCANS
from hopper_mj.experiments.crosscheck.mapping import MECHANISM_FREQUENCY_HZ, TWO_PI
from hopper_mj.experiments.crosscheck.points import DEFAULT_TIMECONST_S, RIGID_STEPS_PER_PERIOD
from hopper_mj.experiments.crosscheck.stats import _f, truthy

VARIANT_NAMES = {"paper": "reduced, paper scheme (d tau 0.01)",
                 "mujoco": f"MuJoCo planar, soft contact ({DEFAULT_TIMECONST_S:g} s)",
                 "mujoco_rigid": f"MuJoCo planar, rigid contact ({RIGID_STEPS_PER_PERIOD} steps "
                                 "per period)"}


def num(v: Any, fmt: str = ".3f") -> str:
    x = _f(v)
    return "-" if not math.isfinite(x) else format(x, fmt)


def _gait(r: Mapping[str, Any]) -> str:
    g = int(_f(r["gait_period"]))
    return f"{g if g else 'irr'}/{int(_f(r['touchdown_interval']))}"


def _flag(r: Mapping[str, Any]) -> str:
    if "sensitive" not in r:
        return ""
    return " S" if truthy(r["sensitive"]) else ""


def _table(head: list[str], rows: list[list[str]]) -> str:
    """A Markdown table of header cells and rows of cells."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(cells) + " |" for cells in rows]
    return "\n".join(lines) + "\n"


def _hop(r: Mapping[str, Any]) -> str:
    return f"{num(r['median_hop_height_a'], '.2f')}/{num(r['max_hop_height_a'], '.2f')}"


def grid_table(grid: dict[str, list[dict[str, Any]]]) -> str:
    head = ["Gamma", "alpha_z", "alpha_x", "events v", "events hop med/max", "events gait",
            "events lift-off", "paper v", "paper gait", "MJ v", "MJ hop med/max", "MJ gait",
            "MJ lift-off", "MJ sep", "rigid v", "rigid hop med/max", "rigid gait",
            "rigid lift-off", "rigid sep"]
    rows = [[f"{e['gamma']:g}", f"{e['alpha_z']:g}", f"{e['alpha_x']:g}",
             num(e["speed_a_omega"]) + _flag(e), _hop(e), _gait(e),
             num(e["liftoff_phase_rad"], ".2f"), num(p["speed_a_omega"]), _gait(p),
             num(m["speed_a_omega"]) + _flag(m), _hop(m), _gait(m),
             num(m["liftoff_phase_rad"], ".2f"), num(m["separation"], ".1e"),
             num(s["speed_a_omega"]) + _flag(s), _hop(s), _gait(s),
             num(s["liftoff_phase_rad"], ".2f"), num(s["separation"], ".1e")]
            for e, p, m, s in zip(grid["events"], grid["paper"], grid["mujoco"],
                                  grid["mujoco_rigid"], strict=True)]
    return _table(head, rows)


def summary_table(summary: dict[str, Any]) -> str:
    names = VARIANT_NAMES
    first = _table(
        ["model vs events", "points", "periodic (events / model / both)",
         "sensitive (events / model)", "speed within 5 % (of both-periodic)", "same gait",
         "median abs dv", "median rel dv", "max abs dv", "others: median abs dv of twin means"],
        [[names[k], f"{s['n']}",
          f"{s['n_ref_periodic']} / {s['n_other_periodic']} / {s['n_periodic_both']}",
          f"{s['n_ref_sensitive']} / {s['n_other_sensitive'] if k != 'paper' else '-'}",
          f"{s['speed_agree']} / {s['n_periodic_both']}",
          f"{s['same_gait']} / {s['n_periodic_both']}", num(s["median_abs_dspeed"]),
          f"{num(100 * s['median_rel_dspeed'], '.1f')} %", num(s["max_abs_dspeed"]),
          f"{num(s['rest_median_abs_dspeed'])} (n = {s['n_rest']})"]
         for k, s in summary.items()])
    second = _table(
        ["model vs events", "reference-periodic points", "speed within 5 %",
         "same touchdown interval", "median abs dv", "90th percentile abs dv"],
        [[names[k], f"{s['n_ref_periodic']}", f"{s['ref_periodic_speed_agree']}",
          f"{s['ref_periodic_same_interval']}", num(s["ref_periodic_median_abs_dspeed"]),
          num(s["ref_periodic_p90_abs_dspeed"])] for k, s in summary.items()])
    return (first + "\nOver the points where the reference is periodic (whatever the other "
            "model does):\n\n" + second)


def convergence_table(conv: list[dict[str, Any]]) -> str:
    def row(r: Mapping[str, Any]) -> list[str]:
        tc = _f(r["contact_timeconst_s"])
        return [f"{r['gamma']:g}", f"{r['alpha_z']:g}", f"{r['alpha_x']:g}", f"{tc:g}",
                f"{tc * TWO_PI * MECHANISM_FREQUENCY_HZ:.3f}", num(r["speed_a_omega"]),
                num(r["median_hop_height_a"]), _gait(r), num(r["liftoff_phase_rad"]),
                num(r["contact_fraction"]), num(r["max_penetration_a"], ".4f")]

    return _table(["Gamma", "alpha_z", "alpha_x", "timeconst (s)", "omega timeconst", "speed",
                   "median hop", "gait", "lift-off phase", "contact fraction",
                   "max penetration (A)"], [row(r) for r in conv])


def reference_table(rows: list[dict[str, Any]]) -> str:
    """The reduced model (events) at the contact-series points."""
    return _table(
        ["Gamma", "alpha_z", "alpha_x", "speed", "median hop", "gait", "lift-off phase",
         "contact fraction"],
        [[f"{r['gamma']:g}", f"{r['alpha_z']:g}", f"{r['alpha_x']:g}",
          num(r["speed_a_omega"]), num(r["median_hop_height_a"]), _gait(r),
          num(r["liftoff_phase_rad"]), num(r["contact_fraction"])] for r in rows])


def _attitude(r: Mapping[str, Any]) -> str:
    return f"{num(r['pitch_rms_rad'], '.4f')} / {num(r['pitch_max_rad'], '.3f')}"


def free_table(free: dict[str, list[dict[str, Any]]]) -> str:
    planar = {(r["gamma"], r["alpha_z"]): r for r in free.get("planar_ref", [])}
    rows = [[f"{r['gamma']:g}", f"{r['alpha_z']:g}", num(p["speed_a_omega"]) + _flag(p),
             f"{num(r['speed_a_omega'])} ({num(r['speed_twin'])}){_flag(r)}", _hop(p), _hop(r),
             _gait(p), _gait(r), num(r["separation"], ".1e"), _attitude(r),
             num(r["roll_max_rad"], ".1e"), num(r["yaw_change_rad"], ".1e"),
             num(r["y_drift_a"], ".2f")]
            for r in free["grid"] if (p := planar.get((r["gamma"], r["alpha_z"]))) is not None]
    return _table(["Gamma", "alpha_z", "planar v", "free v (twin)", "planar hop med/max",
                   "free hop med/max", "planar gait", "free gait", "free sep",
                   "pitch rms / max (rad)", "roll max", "heading change (rad)",
                   "sideways drift (A)"], rows)


def geometry_table(geo: list[dict[str, Any]]) -> str:
    def row(r: Mapping[str, Any]) -> list[str]:
        key = next((k for k in GEOMETRY_SCANS if r.get(k) is not None and
                    math.isfinite(_f(r.get(k)))), None)
        if r["joint"] == "planar":
            key_s, val = "-", "-"
        else:
            key_s = key[:-2] if key else "-"
            val = f"{1e3 * _f(r[key]):g}" if key else "-"
        return [f"{r['gamma']:g}", f"{r['alpha_z']:g}", r["joint"], key_s, val,
                f"{num(r['speed_a_omega'])} ({num(r['speed_twin'])}){_flag(r)}", _hop(r),
                _gait(r), num(r["separation"], ".1e"), _attitude(r),
                num(r["yaw_change_rad"], ".2f")]

    return _table(["Gamma", "alpha_z", "joint", "varied", "value (mm)", "speed (twin)",
                   "hop med/max", "gait", "sep", "pitch rms / max (rad)",
                   "heading change (rad)"], [row(r) for r in geo])


def timestep_table(series: list[dict[str, Any]]) -> str:
    """The timestep series (stats.timestep_series): speeds, errors, observed orders and the
    Richardson extrapolation where the order is clean."""
    steps = series[0]["steps_per_period"] if series else []
    head = (["Gamma", "alpha_z", "alpha_x", "contact"] + [f"v ({n}/period)" for n in steps]
            + ["reference", "error at the finest", "observed orders", "Richardson",
               "its error"])
    return _table(head, [
        [f"{s['gamma']:g}", f"{s['alpha_z']:g}", f"{s['alpha_x']:g}", s["contact"]]
        + [num(v, ".4f") for v in s["speeds"]]
        + [num(s["reference"], ".4f"), num(s["errors"][-1], ".4f"),
           ", ".join(num(o, ".2f") for o in s["orders"]), num(s["richardson"], ".4f"),
           num(s["richardson_error"], ".4f")] for s in series])


def diagnosis_table(rows: list[dict[str, Any]]) -> str:
    """The hard-contact variants (diagnosis.variant_point rows)."""
    return _table(
        ["variant", "speed", "2D speed", "lift-off phase", "2D lift-off phase",
         "exit speed (A omega)"],
        [[str(r["variant"]), num(r["speed_a_omega"], ".4f"),
          num(r["reference_speed_a_omega"], ".4f"), num(r["liftoff_phase_rad"]),
          num(r["reference_liftoff_phase_rad"]), num(r["exit_normal_speed_a_omega"], ".4f")]
         for r in rows])
