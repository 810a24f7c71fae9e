"""The step API (hopper_mj.Hopper / engine.stepper.Stepper) and simulate() built on it:
bit-identical to a plain mj_step loop, named state equal to the recorded columns, the DC
drive's voltage as a control, rendering."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import hopper_mj
from hopper_core import paper
from hopper_mj.engine.runner import run
from hopper_mj.engine.stepper import Stepper, nominal_voltage_v, start_data
from hopper_mj.errors import SimulationDiverged
from hopper_mj.physics import callback
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

CONFIGS = [
    ({}, 0),
    ({"joint": "planar", "drive": "dc", "voltage_v": 3.0}, 3),
    ({"bed": "heightfield", "bed_length_m": 0.12, "bed_slope_deg": 10.0}, 1),
    ({"substrate": "millet", "cutoff": "cubic"}, None),
]
DURATION_S = 0.01


def _reference_loop(params: HopperParams, seed, steps_per_sample: int, n_samples: int):
    """qpos/qvel at every sample of the plainest loop: the model built from the params (the
    run's seed making the bed), the keyframe plus the seeded jitter, mj_step in chunks of
    one sample with the suction callback installed."""
    p = params
    if p.bed != "plane" and p.bed_seed is None:
        p = HopperParams(**{**p.to_dict(), "bed_seed": 0 if seed is None else seed})
    m = hm.build_model(p)
    d, _ = start_data(m, p, seed)
    qpos, qvel = [d.qpos.copy()], [d.qvel.copy()]
    with callback.installed(m):
        for _ in range(n_samples - 1):
            mujoco.mj_step(m, d, nstep=steps_per_sample)
            qpos.append(d.qpos.copy())
            qvel.append(d.qvel.copy())
    return np.array(qpos), np.array(qvel)


@pytest.mark.parametrize("kw,seed", CONFIGS)
def test_simulate_is_bit_identical_to_a_plain_mj_step_loop(kw, seed):
    """simulate() (the stepper through mujoco.rollout chunks) against mj_step: equal bit for
    bit at every sample (the chunked engine before this API was checked the same way)."""
    p = HopperParams(**kw)
    traj = run(p, duration_s=DURATION_S, seed=seed)
    k, n = traj.stats["steps_per_sample"], len(traj.time_s)
    qpos, qvel = _reference_loop(p, seed, k, n)
    assert np.array_equal(traj.qpos, qpos)
    assert np.array_equal(traj.qvel, qvel)


@pytest.mark.parametrize("kw,seed", CONFIGS[:2])
def test_stepping_by_hand_reproduces_the_record_and_its_named_state(kw, seed):
    p = HopperParams(**kw)
    traj = run(p, duration_s=DURATION_S, seed=seed)
    k = traj.stats["steps_per_sample"]
    h = hopper_mj.Hopper(p, seed=seed)
    assert h.timestep_s == h.model.opt.timestep
    for i in range(len(traj.time_s)):
        if i:
            h.step(k)
        assert h.time_s == traj.time_s[i]
        assert np.array_equal(h.data.qpos, traj.qpos[i])
        if i % 10 == 0:  # the named state is what the recorder stores
            assert np.allclose(h.position_m, traj.pos_m[i], rtol=0, atol=1e-15)
            assert h.gap_m == pytest.approx(traj.gap_m[i], abs=1e-15)
            assert h.speed_m_s == pytest.approx(traj.vel_m_s[i, 0], abs=1e-13)
            assert h.rotor_phase_rad == pytest.approx(traj.rotor_phase_rad[i], abs=1e-12)
            assert h.rotor_rate_rad_s == pytest.approx(traj.rotor_rate_rad_s[i], rel=1e-12)
            assert h.in_contact == bool(traj.in_contact[i])
            assert h.normal_force_n == pytest.approx(traj.normal_force_n[i], rel=1e-9,
                                                     abs=1e-12)
            roll, pitch, _ = hopper_mj.engine.trajectory.attitude_rad(traj.quat[i][None])
            assert h.pitch_rad == pytest.approx(pitch[0], abs=1e-15)
            assert h.roll_rad == pytest.approx(roll[0], abs=1e-15)


def test_a_finished_run_leaves_its_stepper_at_the_end():
    from hopper_mj.engine.runner import advance, finish, plan

    p = plan(HopperParams(), duration_s=DURATION_S, seed=0)
    advance([p])
    traj = finish(p)
    assert p.stepper.time_s == pytest.approx(traj.time_s[-1] + p.stepper.timestep_s)
    more = Stepper(HopperParams(), seed=0)
    more.step(p.n_steps + 1)
    assert np.array_equal(p.stepper.state, more.state)


def test_reset_and_state_round_trip():
    h = Stepper(HopperParams(), seed=5)
    start = h.state
    h.step(200)
    later = h.state
    assert not np.array_equal(start, later)
    h.reset(seed=5)
    assert np.array_equal(h.state, start)
    h.state = later
    h.step(10)
    again = Stepper(HopperParams(), seed=5).step(210).state
    assert np.array_equal(h.state, again)
    h.reset(seed=None)  # no jitter: the keyframe itself
    assert h.rotor_phase_rad == HopperParams().phi0_rad
    with pytest.raises(ValueError, match="full physics state"):
        h.state = np.zeros(3)


def test_voltage_is_a_control_of_the_dc_drive_mid_run():
    """In free space (no bed, so no load but the recoil) the DC motor runs at the paper's
    frequency of the voltage set mid-run (Sec. 2: 175 Hz at 3 V)."""
    p = HopperParams(drive="dc", voltage_v=5.5)
    free = hm.build_spec(p, scene=False).compile()
    h = Stepper(p, model=free)
    assert h.voltage_v == 5.5 and h.ctrl[0] == 1.0
    settle = round(0.05 / h.timestep_s)  # ~8 motor time constants
    h.step(settle)
    assert h.rotor_rate_rad_s / (2 * math.pi) == pytest.approx(paper.frequency_at_voltage(5.5),
                                                                rel=0.02)
    h.voltage_v = 3.0
    assert h.ctrl[0] == pytest.approx(paper.frequency_at_voltage(3.0) / p.resolved_frequency_hz)
    h.step(settle)
    assert h.rotor_rate_rad_s / (2 * math.pi) == pytest.approx(paper.frequency_at_voltage(3.0),
                                                                rel=0.02)
    low = Stepper(HopperParams(drive="dc", voltage_v=3.0), model=None)
    low.voltage_v = 5.5  # above the params' voltage: within the model's control range
    assert low.ctrl[0] == pytest.approx(paper.frequency_at_voltage(5.5)
                                        / paper.frequency_at_voltage(3.0))
    h.reset()
    assert h.voltage_v == 5.5


def test_voltage_bad_input_names_itself():
    with pytest.raises(ValueError, match="voltage_v is a control of drive='dc'"):
        Stepper(HopperParams()).voltage_v = 4.0
    h = Stepper(HopperParams(drive="dc", joint="planar"))
    with pytest.raises(ValueError, match="voltage_v=9"):
        h.voltage_v = 9.0
    assert nominal_voltage_v(HopperParams(frequency_hz=220.0)) == pytest.approx(4.0)
    assert nominal_voltage_v(HopperParams(frequency_hz=100.0)) is None
    assert Stepper(HopperParams()).voltage_v is None


def test_step_bad_input_and_divergence(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warning to ./MUJOCO_LOG.TXT
    h = Stepper(HopperParams(joint="planar"))
    with pytest.raises(ValueError, match="n=0"):
        h.step(0)
    with pytest.raises(ValueError, match="seed=-1"):
        h.reset(seed=-1)
    h.data.qvel[0] = np.nan
    with pytest.raises(SimulationDiverged, match="unstable"):
        h.step(10)
    with pytest.raises(ValueError, match="either params or"):
        Stepper(HopperParams(), substrate="millet")


def test_keywords_make_the_params():
    h = Stepper(substrate="millet", joint="planar")
    assert h.params.substrate == "millet" and h.model.nq == 3
    assert "millet" in repr(h)


def test_render_returns_an_rgb_array_showing_the_platform():
    from hopper_mj.errors import RenderBackendUnavailable

    with hopper_mj.Hopper(HopperParams(joint="planar")) as h:
        h.step(100)
        try:
            image = h.render(160, 96)
        except RenderBackendUnavailable as exc:
            pytest.skip(f"no off-screen GL: {exc}")
        assert image.shape == (96, 160, 3) and image.dtype == np.uint8
        foam = np.array([0.95, 0.55, 0.65]) * 255  # the platform's material
        close = np.abs(image.astype(float) - foam).max(axis=2) < 60
        assert close.mean() > 0.02  # the pink foam is in view
        again = h.render(160, 96)
        assert np.array_equal(image, again)  # same pose, same picture (one renderer)


def test_named_state_follows_changes_made_directly_on_data():
    """A direct mujoco.mj_step or a qpos edit is noticed: the named state is that of the
    state now (the same as a fresh stepper set to it), and reading it twice computes once."""
    from unittest import mock

    s = Stepper(HopperParams())
    s.step(200)
    first = s.gap_m
    mujoco.mj_step(s.model, s.data, nstep=3)
    s.data.qpos[2] += 1e-4  # and lift the platform by 0.1 mm
    fresh = Stepper(HopperParams())
    fresh.state = s.state
    assert s.gap_m == fresh.gap_m != first
    assert s.pitch_rad == fresh.pitch_rad and s.time_s == fresh.time_s
    forward = mujoco.mj_forward
    with mock.patch.object(mujoco, "mj_forward", side_effect=forward) as spy:
        _ = s.gap_m, s.pitch_rad, s.quat
        assert spy.call_count == 0  # nothing changed since the last read
        s.data.ctrl[0] *= 1.01  # a control counts: the contact force depends on it
        _ = s.gap_m
        assert spy.call_count == 1
