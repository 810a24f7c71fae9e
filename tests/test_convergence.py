"""The convergence table's verdict (docs/convergence.md): rows against their smallest step."""

from __future__ import annotations

from hopper_mj.experiments import convergence as conv
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams


def _row(dt, speed, sd=0.0, hop=1.6, interval=1, v_s=12.6, joint="free"):
    return {"joint": joint, "dt_s": dt, "v_s_m_s": v_s, "speed_a_omega": speed,
            "speed_sd": sd, "median_hop_a": hop, "touchdown_interval": interval}


def test_each_row_is_judged_against_the_smallest_timestep_of_its_bed_and_joint():
    ref, other_bed = _row(5e-6, 0.558), _row(1e-5, 0.40, v_s=40.0)
    rows = [_row(4e-5, 0.5579), ref, other_bed,
            _row(2e-5, 0.50),  # speed 10 % off, no scatter
            _row(2e-5, 0.50, sd=0.05),  # within twice the combined scatter
            _row(2e-5, 0.558, hop=1.7),  # median hop 6 % off
            _row(2e-5, 0.558, interval=2),  # another gait
            _row(4e-5, 0.558, v_s=40.0),  # 40 % faster than its own bed's reference
            _row(4e-5, 0.558, joint="planar")]  # the only planar row: its own reference
    assert conv.verdicts(rows) == [True, True, True, False, True, False, False, False, True]


def test_the_cases_hold_each_beds_default_timestep_and_the_checks_coarser_ones():
    """The table checks the timestep that simulations use by default, down to smaller ones,
    and at the default and stiff beds coarser ones, each inside the Winkler bed's stability
    check (building the model refuses a timestep beyond it)."""
    for joint in ("planar", "free"):
        by_bed: dict[float, list[float]] = {}
        for j, dt, v_s in conv.CASES:
            if j == joint:
                by_bed.setdefault(v_s, []).append(dt)
        assert len(by_bed) == 3
        assert HopperParams().bed_shear_wave_speed_m_s in by_bed
        for v_s, dts in by_bed.items():
            default = hm.resolved_timestep_s(HopperParams(joint=joint,
                                   bed_shear_wave_speed_m_s=v_s))
            assert default in dts and dts == sorted(dts, reverse=True)
            assert len([dt for dt in dts if dt < default]) >= 1
            for dt in dts[: dts.index(default)]:
                p = HopperParams(joint=joint, bed_shear_wave_speed_m_s=v_s, timestep_s=dt)
                hm.check_suction_stability(p, hm.build_model(p))
