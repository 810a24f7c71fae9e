"""benchmarks/bench_callback_parts.py: its harness builds and times every part, and the
alternative kernel it measures is the same law as the library's lane sums."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hopper_mj.engine.runner import STATE_SPEC
from hopper_mj.physics import native
from hopper_mj.physics.model import KEYFRAME, build_model
from hopper_mj.physics.params import HopperParams


@pytest.fixture(scope="module")
def bench(load_benchmark):
    return load_benchmark("bench_callback_parts")  # it imports bench_step from benchmarks/


def _tilted_moving_states(m: mujoco.MjModel, n: int) -> np.ndarray:
    """n states near the bed, tilted and moving (the grid form's torque terms all live)."""
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    out = np.empty((n, mujoco.mj_stateSize(m, STATE_SPEC)))
    for i in range(n):
        mujoco.mj_resetDataKeyframe(m, d, m.key(KEYFRAME).id)
        q = d.qpos[3:7] + rng.normal(scale=0.05, size=4)
        d.qpos[3:7] = q / np.linalg.norm(q)
        d.qpos[2] += rng.uniform(0, 1e-3)
        d.qvel[:6] = rng.normal(scale=[0.3, 0.3, 0.3, 5.0, 5.0, 5.0])
        mujoco.mj_getState(m, d, out[i], STATE_SPEC)
    return out


@pytest.mark.skipif(not native.simd_path(), reason="the grid form runs in AVX2 lanes only")
@pytest.mark.parametrize("patches", [4, 8, 12])
def test_grid_moment_form_is_the_lane_sums_law_to_rounding(bench, patches):
    """Six moments and R S2 R^T give the patches' summed force and torque: within 1e-13 of
    the largest component on tilted, spinning states for 16 patches (the torque's
    cancellation between patches is where the two orders differ most), on one and on several
    lane groups; the rounding of a sum grows with its n^2 terms (12 x 12: 6.7e-13)."""
    m = build_model(HopperParams(contact="soft", aero_patches=patches,
                                 suction_model="local"))  # the suction alone
    h = bench.harness()
    assert bench.grid_difference(h, m, _tilted_moving_states(m, 200)) < 1e-13 * patches**2 / 16


def test_every_part_is_timed_on_the_default_model(bench):
    m = build_model(HopperParams(contact="soft", suction_model="local",
                                 aero_patches=8))  # the suction alone: the parts it times
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(KEYFRAME).id)
    mujoco.mj_forward(m, d)
    h = bench.harness()
    for part in bench.PARTS:
        sec = h.hopper_bench_part(m._address, d._address, part, 1000)
        if (part == 7 and not native.simd_path()) or part == 8:  # 8: no bed on "soft"
            assert sec == -1
        else:
            assert 0 < sec < 1e-4, (part, sec)
    assert h.hopper_bench_part(m._address, d._address, 99, 10) == -1  # no such part


def test_bed_points_are_counted_and_timed_by_the_laws_own_tests(bench):
    """On the Winkler bed the harness counts the bearing points as the Python law does
    (AeroLaw.bed_forces: a point bears where its normal force is positive), -1 where their
    extent is clear of the bed, and times add_bed_forces."""
    from hopper_mj.physics.aero import AeroLaw

    m = build_model(HopperParams(suction_model="local", aero_patches=8))
    law = AeroLaw.from_model(m)
    d = mujoco.MjData(m)
    h = bench.harness()
    counts = []
    for st in _tilted_moving_states(m, 100):
        mujoco.mj_setState(m, d, st, STATE_SPEC)
        mujoco.mj_forward(m, d)
        vel6 = np.empty(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, law.body_id, vel6, 0)
        b = law.body_id
        _, f = law.bed_forces(d.xpos[b], d.xmat[b].reshape(3, 3), vel6[3:], vel6[:3])
        got = h.hopper_bench_bed_points(m._address, d._address)
        want = int((f[:, 2] > 0).sum())
        assert got == want or (got == -1 and want == 0)
        counts.append(got)
    assert min(counts) == -1 and max(counts) > 0  # both cases occur among the states
    mujoco.mj_resetDataKeyframe(m, d, m.key(KEYFRAME).id)  # the start: 0.5 A above the bed
    mujoco.mj_forward(m, d)
    assert h.hopper_bench_bed_points(m._address, d._address) == -1
    base_z = law.winkler.points[:, 2].min()
    d.qpos[2], d.qvel[:] = law.bed.height_m - base_z - 1e-6, 0.0  # level, pressed in 1 um
    mujoco.mj_forward(m, d)  # at rest in the bed every point bears its share
    assert h.hopper_bench_bed_points(m._address, d._address) == 64
    assert 0 < h.hopper_bench_part(m._address, d._address, 8, 1000) < 1e-4
