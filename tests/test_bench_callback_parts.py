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
def test_grid_moment_form_is_the_lane_sums_law_to_rounding(bench):
    """Six moments and R S2 R^T give the patches' summed force and torque: within 1e-13 of
    the largest component on tilted, spinning states (the torque's cancellation between
    patches is where the two orders differ most)."""
    m = build_model(HopperParams(contact="soft"))  # the suction alone: the parts it times
    h = bench.harness()
    assert bench.grid_difference(h, m, _tilted_moving_states(m, 200)) < 1e-13


def test_every_part_is_timed_on_the_default_model(bench):
    m = build_model(HopperParams(contact="soft"))  # the suction alone: the parts it times
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(KEYFRAME).id)
    mujoco.mj_forward(m, d)
    h = bench.harness()
    for part in bench.PARTS:
        sec = h.hopper_bench_part(m._address, d._address, part, 1000)
        if part == 7 and not native.simd_path():
            assert sec == -1
        else:
            assert 0 < sec < 1e-4, (part, sec)
    assert h.hopper_bench_part(m._address, d._address, 99, 10) == -1  # no such part
