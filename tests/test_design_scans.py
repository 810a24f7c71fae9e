"""The O6 venting and O9 motor-placement scans (hopper_mj.experiments.design_scans)."""

from __future__ import annotations

import itertools
import math

import pytest

from hopper_mj.experiments import design_scans as D
from hopper_mj.experiments import validation as V
from hopper_mj.physics.params import HopperParams


def _holed(n: int, d_m: float) -> HopperParams:
    return HopperParams(substrate="glass", voltage_v=D.VOLTAGE_V, base_holes_per_side=n,
                        base_hole_diameter_m=d_m)


def test_open_area_is_the_holes_circles_over_the_base():
    p = _holed(4, 1e-3)
    assert D.open_area_fraction(p) == pytest.approx(16 * math.pi * 0.5e-3**2 / 0.04**2,
                                                    rel=1e-12)
    assert D.open_area_fraction(HopperParams(substrate="glass")) == 0.0


def test_more_or_wider_holes_vent_the_film_more():
    """alpha_z falls strictly along both axes of the scan's grid, below the flat base's."""
    flat = HopperParams(substrate="glass", voltage_v=D.VOLTAGE_V).resolved_alpha_z
    grid = [[_holed(n, d).resolved_alpha_z for d in D.HOLE_DIAMETERS_M]
            for n in D.HOLES_PER_SIDE]
    for row in grid:
        assert all(a > b for a, b in itertools.pairwise(row)) and row[0] < flat
    for col in zip(*grid, strict=True):
        assert all(a > b for a, b in itertools.pairwise(col))


def _run(speed: float, tilt: float, n: int, d_m: float) -> dict:
    return {"params": _holed(n, d_m) if n else HopperParams(substrate="glass"),
            "3d": {"speed_cm_s": speed, "max_tilt_deg": tilt, "apex_median_a": 1.0,
                   "apex_max_a": 2.0}}


def test_venting_verdicts_tell_faster_slower_and_flipping_bases():
    res = {"flat": _run(5.0, 1.0, 0, 0.0),
           "a": _run(5.1, 1.0, 1, 0.5e-3),                # just faster, steady
           "b": _run(4.9, D.FLIP_DEG, 2, 1e-3),           # slower, at the flip's edge: steady
           "c": _run(9.0, D.FLIP_DEG + 0.1, 4, 1e-3)}     # faster but flipping
    v = D.venting_verdicts(res)
    assert v["faster"] == {"a": True, "b": False, "c": True}
    assert v["flips"] == {"a": False, "b": False, "c": True}
    assert v["weakest_steady_alpha_z"] == res["a"]["params"].resolved_alpha_z
    assert v["strongest_flipping_alpha_z"] == res["c"]["params"].resolved_alpha_z
    text = D.venting_markdown(res)
    assert "Faster than the flat base: 2 of 3; flipping: 1; slower without flipping: b." in text


def test_venting_seed_lines_keep_only_verdicts_that_hold_at_every_seed():
    """A base faster and steady at one seed but flipping at another is named with its
    per-seed speeds and tilts and is not counted; the strong-film count uses alpha_z."""
    def scan(c_tilt: float) -> dict:
        return {"flat": _run(5.0, 1.0, 0, 0.0), "a": _run(6.0, 1.0, 1, 0.5e-3),
                "c": _run(9.0, c_tilt, 4, 1e-3)}

    by_seed = {0: scan(1.0), 1: scan(1.0), 2: scan(D.FLIP_DEG + 10)}
    text = D.venting_markdown(by_seed[0], by_seed)
    assert ("- At every one of seeds 0, 1, 2 (flat: 5.0/5.0/5.0 cm/s): faster than the flat "
            "base without flipping, 1 of 2; the verdict changes with the seed for c "
            "(9.0/9.0/9.0 cm/s, largest tilt 1/1/55 deg).") in text
    strong = sum(_holed(n, d).resolved_alpha_z >= D.STEADY_ALPHA_Z
                 for n, d in ((1, 0.5e-3), (4, 1e-3)))
    assert _holed(1, 0.5e-3).resolved_alpha_z >= D.STEADY_ALPHA_Z
    assert f"faster without flipping at every seed, 1 of {strong}." in text


def test_placement_seed_line_names_placements_faster_at_every_seed():
    def scan(fast: float) -> dict:
        return {k: {"3d": {"speed_cm_s": v, "tilt_amplitude_deg": 0.5, "hops_per_period": 1.0,
                           "period1_periods": 10, "yaw_drift_deg": 0.0}}
                for k, v in (("centred", 10.0), ("up", 8.0), ("along", fast))}

    by_seed = {0: scan(12.0), 1: scan(11.0), 2: scan(9.0)}
    assert "at every one of seeds 0, 1, 2: none." in D.placement_markdown(by_seed[0], by_seed)
    by_seed[2] = scan(10.5)
    assert ("at every one of seeds 0, 1, 2: along (1.05-1.20 x)."
            in D.placement_markdown(by_seed[0], by_seed))


def test_placement_scans_centred_run_is_the_scorecards_poppy_run():
    """The scan's centred motor (offset 0, rise 0) is the scorecard's poppy seeds at 5.5 V."""
    scan = D.placement_scan(duration_s=0.3, progress=False)
    plain = V.measure_all({"p": {"substrate": "poppy", "voltage_v": D.VOLTAGE_V}},
                          duration_s=0.3, progress=False, two_d=False)
    assert scan["centred"]["3d"] == plain["p"]["3d"]
    assert scan["along +10 mm"]["params"].motor_offset_m == (10e-3, 0.0)
    assert scan["raised 5 mm"]["params"].motor_height_m == pytest.approx(
        HopperParams().motor_height_m + 5e-3, abs=1e-15)
    text = D.placement_markdown(scan)
    faster = [k for k in scan if k != "centred"
              and scan[k]["3d"]["speed_cm_s"] > scan["centred"]["3d"]["speed_cm_s"]]
    assert f"Faster than the centred motor: {', '.join(faster) or 'none'}." in text
