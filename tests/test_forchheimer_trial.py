"""benchmarks/forchheimer_trial.py: the bed's inertial (Forchheimer) term on the pressure
field, against its closed forms and its Darcy limit."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import hopper_mj
from hopper_core import airflow, paper
from hopper_core.estimates import permeability_m2
from hopper_mj.physics import aero, pressure_field
from hopper_mj.physics.params import HopperParams


@pytest.fixture(scope="module")
def trial(load_benchmark):
    return load_benchmark("forchheimer_trial")


@pytest.fixture(scope="module")
def law():
    out = aero.law_of(hopper_mj.Hopper(HopperParams(substrate="millet", voltage_v=5.5)).model)
    assert out is not None and out.field_conductance is not None
    return out


def test_forchheimer_speed_is_where_the_terms_match(trial):
    """At u_F the inertial term rho beta u^2 equals Darcy's mu u / kappa; u_F ~ 1/sqrt(kappa)."""
    a, b = 150.0, 1.75
    u_f = trial.forchheimer_speed_m_s("millet", (a, b))
    kappa = permeability_m2(paper.substrate("millet").slope_m_s_pa)
    beta = b / (math.sqrt(a * kappa) * airflow.BED_POROSITY**1.5)
    darcy = paper.AIR_DYNAMIC_VISCOSITY_PA_S * u_f / kappa
    assert paper.AIR_DENSITY_KG_M3 * beta * u_f**2 == pytest.approx(darcy, rel=1e-12)
    assert trial.forchheimer_speed_m_s("millet", (a, b), slope_factor=4.0) == pytest.approx(
        u_f / 2.0, rel=1e-12)


def test_a_uniform_heave_at_contact_scales_the_bed_by_one_plus_v_over_u_f(trial, law):
    """Film closed, every patch at v: the bed's flux is v, so the factor is 1 + |v| / u_F
    and the pressures are the Darcy field's times it."""
    term = trial.Forchheimer(law, 2.0)
    n = law.patch_weight.size
    v = np.full(n, -0.5)
    gaps = np.zeros(n)
    p, factor = term.pressures(gaps, v)
    assert factor == pytest.approx(1.25, rel=1e-12)
    darcy = pressure_field.field_pressures(law.field_conductance, law.film_scale, term.side,
                                           gaps, v)
    np.testing.assert_allclose(p, 1.25 * darcy, rtol=1e-9)


def test_without_the_term_the_trial_adds_nothing(trial, law):
    """u_F -> infinity: the field is the model's and the added force is zero."""
    model = hopper_mj.Hopper(HopperParams(substrate="millet", voltage_v=5.5)).model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    data.qvel[2] = -0.3
    mujoco.mj_forward(model, data)
    term = trial.Forchheimer(law, math.inf)
    data.qfrc_applied[:] = 0.0
    term.apply(law, model, data)
    assert np.all(data.qfrc_applied == 0.0)
    trial.Forchheimer(law, 1.0).apply(law, model, data)
    assert np.any(data.qfrc_applied != 0.0)
