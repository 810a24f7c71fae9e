"""The convergence table's verdict (docs/convergence.md): rows against their smallest step."""

from __future__ import annotations

from hopper_mj.experiments import convergence as conv
from hopper_mj.physics.params import HopperParams


def _row(dt, speed, sd=0.0, hop=1.6, interval=1, tc=1e-4, joint="free"):
    return {"joint": joint, "dt_s": dt, "timeconst_s": tc, "speed_a_omega": speed,
            "speed_sd": sd, "median_hop_a": hop, "touchdown_interval": interval}


def test_each_row_is_judged_against_the_smallest_timestep_of_its_bed_and_joint():
    ref, other_bed = _row(5e-6, 0.558), _row(1e-5, 0.40, tc=4e-5)
    rows = [_row(4e-5, 0.5579), ref, other_bed,
            _row(2e-5, 0.50),  # speed 10 % off, no scatter
            _row(2e-5, 0.50, sd=0.05),  # within twice the combined scatter
            _row(2e-5, 0.558, hop=1.7),  # median hop 6 % off
            _row(2e-5, 0.558, interval=2),  # another gait
            _row(4e-5, 0.558, tc=4e-5),  # 40 % faster than its own bed's reference
            _row(4e-5, 0.558, joint="planar")]  # the only planar row: its own reference
    assert conv.verdicts(rows) == [True, True, True, False, True, False, False, False, True]


def test_the_cases_start_at_each_beds_default_timestep():
    """The table checks the timestep that simulations use by default, down to smaller ones."""
    for joint in ("planar", "free"):
        by_tc: dict[float, list[float]] = {}
        for j, dt, tc in conv.CASES:
            if j == joint:
                by_tc.setdefault(tc, []).append(dt)
        assert len(by_tc) == 3
        default_tc = HopperParams().resolved_solref_timeconst_s
        assert by_tc[default_tc][0] == HopperParams().resolved_timestep_s
        for dts in by_tc.values():
            assert dts == sorted(dts, reverse=True) and len(dts) >= 2
