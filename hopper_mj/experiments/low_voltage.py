"""What the 3 V observations need of the suction: the three granular beds at 3 V with alpha_z
scaled down.

At 3 V the law's alpha_z (Eq. alphaz_meas, ~ 1 / f) is 1.6 times its 5.5 V value, and both
models gallop once a period there, flat and low: no period doubling on cornmeal (O4) and no
long jumps (O10). :func:`suction_scan` reruns poppy seeds, cornmeal and millet at 3 V with
alpha_z times each of :data:`SUCTION_SCALES` (h follows, as the film's share of a weaker
law), 3D and 2D; :func:`markdown` tabulates the runs and says at which scales each 3 V
criterion holds, with the criteria of docs/validation.md. It measures what the law would
have to give; it is not a fit (the default model keeps scale 1).
"""

from __future__ import annotations

from typing import Any

from hopper_core import estimates
from hopper_mj.experiments.observe import (
    BED_HEIGHT_A,
    DURATION_S,
    GRANULAR,
    LONG_JUMP_FRACTION,
    STRETCH_PERIODS,
    VISIBLE_TILT_DEG,
    measure_all,
)
from hopper_mj.physics.params import HopperParams

VOLTAGE_V = 3.0
SUCTION_SCALES = (1.0, 0.5, 0.35, 0.25, 0.18, 0.125, 0.09)
"""alpha_z / the law's alpha_z, from the law down to the tenth at which the flat gait is gone."""


def _name(bed: str, scale: float) -> str:
    return f"{bed}_x{scale:g}"


def suction_scan(*, duration_s: float = DURATION_S, progress: bool = True
                 ) -> dict[str, dict[str, Any]]:
    """measure_all's results for every bed and scale (names ``bed_x<scale>``), seed 0."""
    specs = {}
    for bed in GRANULAR:
        law = HopperParams(substrate=bed, voltage_v=VOLTAGE_V).resolved_alpha_z
        for s in SUCTION_SCALES:
            specs[_name(bed, s)] = {"substrate": bed, "voltage_v": VOLTAGE_V,
                                    "alpha_z": s * law}
    return measure_all(specs, duration_s=duration_s, progress=progress, label="3 V scan")


def verdicts(res: dict[str, dict[str, Any]], model: str) -> dict[float, dict[str, bool]]:
    """Per scale, whether the 3 V criteria hold in ``model`` ("3d" or "2d"): O2 at 3 V (every
    bed's one-period run >= 10 periods, its hops <= 2 A), O4 (cornmeal's two-period run >= 10
    periods), O5 at 3 V (3D only: every tilt amplitude below 1 deg) and O10 (the highest hop
    of the three >= half of A Gamma / 2)."""
    out = {}
    for s in SUCTION_SCALES:
        runs = [res[_name(b, s)][model] for b in GRANULAR]
        reach = estimates.max_hop_height_a(res[_name("poppy", s)]["3d"]["gamma"])
        v = {"O2 (3 V)": all(m["period1_periods"] >= STRETCH_PERIODS
                             and m["period1_max_apex_a"] <= BED_HEIGHT_A for m in runs),
             "O4": res[_name("cornmeal", s)][model]["period2_periods"] >= STRETCH_PERIODS,
             "O10": max(m["apex_max_a"] for m in runs) >= LONG_JUMP_FRACTION * reach}
        if model == "3d":
            v["O5 (3 V)"] = all(m["tilt_amplitude_deg"] < VISIBLE_TILT_DEG for m in runs)
        out[s] = v
    return out


def _scales(ok: dict[float, bool]) -> str:
    hits = [f"{s:g}" for s, v in ok.items() if v]
    return ", ".join(hits) if hits else "none"


def markdown(res: dict[str, dict[str, Any]]) -> str:
    """The scan's section of docs/validation.md (computed text only)."""
    reach = estimates.max_hop_height_a(res[_name("poppy", 1.0)]["3d"]["gamma"])
    lines = ["## The 3 V rows against the suction's strength", "",
             f"Poppy seeds, cornmeal and millet at {VOLTAGE_V:g} V with alpha_z scaled from the "
             "law's value down (h follows), free joint, seed 0 "
             "(hopper_mj.experiments.low_voltage). Per bed: alpha_z, then 3D / 2D: speed "
             "(cm/s), longest one-period run and two-period run (periods), highest hop (A); "
             "3D tilt amplitude (deg). O10 asks a hop of "
             f"{LONG_JUMP_FRACTION * reach:.1f} A.", "",
             "| scale | bed | alpha_z | speed | one-period run | two-period run | highest hop "
             "| tilt |", "|---|---|---|---|---|---|---|---|"]
    for s in SUCTION_SCALES:
        for b in GRANULAR:
            r = res[_name(b, s)]
            m3, m2 = r["3d"], r["2d"]
            lines.append(
                f"| {s:g} | {b} | {r['params'].resolved_alpha_z:.3g} | "
                f"{m3['speed_cm_s']:.1f} / {m2['speed_cm_s']:.1f} | "
                f"{m3['period1_periods']} / {m2['period1_periods']} | "
                f"{m3['period2_periods']} / {m2['period2_periods']} | "
                f"{m3['apex_max_a']:.2f} / {m2['apex_max_a']:.2f} | "
                f"{m3['tilt_amplitude_deg']:.2f} |")
    lines += [""]
    for model, label in (("3d", "3D"), ("2d", "2D")):
        v = verdicts(res, model)
        keys = list(next(iter(v.values())))
        parts = [f"{k} at scales {_scales({s: v[s][k] for s in v})}" for k in keys]
        together = {s: all(v[s].values()) for s in v}
        lines.append(f"- {label}: " + "; ".join(parts)
                     + f"; all of them at once: {_scales(together)}.")
    lines.append("")
    return "\n".join(lines)


__all__ = ["SUCTION_SCALES", "VOLTAGE_V", "markdown", "suction_scan", "verdicts"]
