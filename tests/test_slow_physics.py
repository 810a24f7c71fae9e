"""Long physics checks (marked slow; .ci/run runs them in its second pass)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hopper_mj.engine.batch import simulate_many
from hopper_mj.engine.runner import initial_data
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("joint", ["free", "planar"])
def test_free_space_momentum_is_conserved_for_two_seconds(joint):
    """No bed, no gravity, the rotor at 285 Hz for 2 s (~50 000 RK4 steps of 4e-5 s): the
    centre of mass does not accelerate (semi-implicit Euler drifted by 0.2 m/s^2 here), the
    rotor holds its phase and the platform does not spin up."""
    p = HopperParams(joint=joint, gravity_m_s2=0.0, aero=False)
    m = hm.build_model(p, scene=False)
    d, phase0 = initial_data(m, p, None)
    n_period = round(1 / (p.resolved_frequency_hz * hm.resolved_timestep_s(p)))
    com, ang = [], []
    for _ in range(570):  # 2 s
        mujoco.mj_step(m, d, nstep=n_period)
        mujoco.mj_forward(m, d)
        mujoco.mj_subtreeVel(m, d)
        com.append(d.subtree_linvel[0].copy())
        if joint == "free":
            ang.append(d.subtree_angmom[0].copy())
    com = np.array(com)
    # spurious centre-of-mass acceleration below 1e-7 g (semi-implicit Euler: 2e-2 g)
    assert np.abs(com).max() / d.time < 1e-7 * 9.8
    if joint == "free":
        ang = np.array(ang)
        assert np.abs(ang - ang[0]).max() < 1e-6 * np.abs(ang).max()
    hinge = m.jnt_qposadr[m.joint(hm.HINGE).id]
    assert abs(d.qpos[hinge] - (p.omega_rad_s * d.time + phase0)) < 1e-6


def test_batch_of_two_second_runs_is_deterministic():
    configs = [dict(duration_s=2.0, seed=s) for s in (0, 1)]
    a = simulate_many(configs, nthread=2)
    b = simulate_many(configs, nthread=1)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.qpos, y.qpos) and np.array_equal(x.touchdown_s, y.touchdown_s)
