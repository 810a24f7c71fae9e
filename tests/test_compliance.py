"""The bed as Lysmer's spring and dashpot, and MuJoCo's soft contact acting like it."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hopper_mj.physics import compliance
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import MIN_STEPS_PER_TIMECONST, HopperParams

M, L = 1.4e-3, 0.04


def test_lysmer_formulas_and_the_damping_ratio_independent_of_stiffness():
    r = math.sqrt(L * L / math.pi)
    rho, nu = compliance.BED_BULK_DENSITY_KG_M3, compliance.BED_POISSON_RATIO
    b = (1 - nu) * M / (4 * rho * r**3)  # Lysmer's mass ratio
    ratios = []
    for v in (8.0, 18.0, 40.0):
        c = compliance.lysmer_contact(length_m=L, width_m=L, mass_kg=M, shear_wave_speed_m_s=v)
        g = rho * v * v
        assert c.stiffness_n_m == pytest.approx(4 * g * r / (1 - nu), rel=1e-12)
        assert c.damping_n_s_m == pytest.approx(3.4 * r * r * math.sqrt(rho * g) / (1 - nu),
                                                rel=1e-12)
        assert c.dampratio == pytest.approx(0.425 / math.sqrt(b), rel=1e-12)
        ratios.append(c.timeconst_s * v)
    assert np.ptp(ratios) < 1e-12 * ratios[0]  # tc ~ 1 / V_s


def test_params_use_the_bed_compliance():
    p = HopperParams()
    c = p.bed_contact
    assert p.resolved_solref_timeconst_s == c.timeconst_s
    assert p.resolved_solref_dampratio == c.dampratio
    assert hm.resolved_timestep_s(p) <= c.timeconst_s / MIN_STEPS_PER_TIMECONST
    g = HopperParams(substrate="glass")
    assert g.resolved_solref_timeconst_s == compliance.SOLID_TIMECONST_S


def test_mujoco_soft_contact_has_the_spring_dashpot_free_response():
    """A sphere of mass M hits a plane at v0 with no gravity: MuJoCo's penetration follows
    x'' = -(k/M) x - (c/M) x' (the free response the solref was mapped to), to within the
    impedance's drift from dmin over the sub-mm depth."""
    bed = compliance.lysmer_contact(length_m=L, width_m=L, mass_kg=M)
    xml = f"""<mujoco><option timestep="1e-7" gravity="0 0 0" integrator="RK4"/>
      <worldbody><geom type="plane" size="1 1 .1" condim="1"
          solref="{bed.timeconst_s!r} {bed.dampratio!r}"/>
        <body pos="0 0 0.01"><freejoint/><geom type="sphere" size="0.01" mass="{M!r}"
          condim="1" solref="{bed.timeconst_s!r} {bed.dampratio!r}"/></body>
      </worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    v0 = 0.1
    d.qvel[2] = -v0
    mujoco.mj_forward(m, d)
    ts, xs = [], []
    for _ in range(int(4 * bed.timeconst_s / m.opt.timestep)):
        mujoco.mj_step(m, d)
        ts.append(d.time)
        xs.append(d.qpos[2] - 0.01)  # negative: penetration
    t, x = np.array(ts), np.array(xs)
    k, c = bed.stiffness_n_m / M, bed.damping_n_s_m / M
    s1, s2 = (-c + math.sqrt(c * c - 4 * k)) / 2, (-c - math.sqrt(c * c - 4 * k)) / 2
    want = -v0 * (np.exp(s1 * t) - np.exp(s2 * t)) / (s1 - s2)
    err = np.max(np.abs(x - want)) / np.max(np.abs(want))
    assert err < 5e-3, err
