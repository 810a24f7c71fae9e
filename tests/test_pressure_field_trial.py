"""benchmarks/pressure_field_trial.py: the suction's bed and film paths as fields on the
patches, their limits and their shares against the continuum's closed forms."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import hopper_mj
from hopper_core.suction import suction_cutoff
from hopper_mj.physics import aero
from hopper_mj.physics.params import LOCAL_LAW_MODEL, HopperParams


@pytest.fixture(scope="module")
def trial(load_benchmark):
    return load_benchmark("pressure_field_trial")


@pytest.fixture(scope="module")
def law():
    out = aero.law_of(hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5,
                                                    **LOCAL_LAW_MODEL)).model)
    assert out is not None
    return out


@pytest.fixture(scope="module")
def static(trial):
    return trial.bed_resistance(0.0)


def test_local_paths_are_the_law(trial, law):
    """With C_bed = 1 and the local film the field is the law's p = v / (1 + (g / h)^3)."""
    field = trial.PressureField(law, None, field_film=False)
    rng = np.random.default_rng(1)
    gap, v = rng.uniform(-0.2, 2.0, 64), rng.normal(size=64)
    np.testing.assert_allclose(field.pressures(gap, v),
                               v * suction_cutoff(gap, law="cubic", h=law.h), rtol=1e-12)


def test_the_local_field_adds_nothing_to_the_model(trial,
                                                   static):
    hop = hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW_MODEL),
                           seed=0)
    m, d = hop.model, hop.data
    d.qpos[3:7] = [np.cos(0.01), 0.0, np.sin(0.01), 0.0]
    d.qvel[:6] = [0.1, 0.0, -0.05, 0.2, -3.0, 0.1]
    mujoco.mj_forward(m, d)
    model_law = aero.law_of(m)
    d.qfrc_applied[:] = 0.0
    trial.PressureField(model_law, None, field_film=False).apply(model_law, m, d)
    assert np.abs(d.qfrc_applied).max() < 1e-15
    trial.PressureField(model_law, static, field_film=True).apply(model_law, m, d)
    assert np.abs(d.qfrc_applied[:6]).max() > 1e-6  # the fields differ from the law


def test_the_beds_field_has_the_laws_heave_and_the_half_spaces_tilt_share(trial, law, static):
    """Normalised to the static heave; its tilt share on 8 x 8 patches is the continuum's
    8/15 within 2 %."""
    field = trial.PressureField(law, static, field_film=False)
    assert field.pressures(np.zeros(64), np.ones(64)).mean() == pytest.approx(1.0, rel=1e-10)
    assert trial.tilt_share(field) == pytest.approx(8.0 / 15.0, rel=0.02)


def test_the_compressible_field_is_bed_share_trials(trial, law, static, load_benchmark):
    """At the motor's frequency on poppy seeds: the heave's Re F / F(0) within 1 % and the
    share against it within 3 % of the continuum's (docs/bed_share.md)."""
    bs = load_benchmark("bed_share_trial")
    k = bs.bed_factors("poppy", 5.5)
    field = trial.PressureField(law, trial.bed_resistance(k["omega_l2_over_d"]),
                                field_film=False, static_bed=static)
    heave = field.pressures(np.zeros(64), np.ones(64)).mean()
    assert heave == pytest.approx(k["heave"], rel=0.01)
    assert trial.tilt_share(field) / heave == pytest.approx(k["share_dynamic"], rel=0.03)


def test_the_films_field_has_the_laws_heave_and_a_tilt_share_near_the_squares(trial, law):
    """Far above the cutoff the film alone carries the suction: its heave is the law's
    (h / g)^3 to 1 % (the bed's conductance 1 beside it), its tilt share the square film's
    0.330 within the 8 x 8 cells' 15 %."""
    field = trial.PressureField(law, None, field_film=True)
    gap = 4.0
    s = (gap / law.h) ** 3
    heave = field.pressures(np.full(64, gap), np.ones(64)).mean()
    assert heave * s == pytest.approx(1.0, rel=0.01)
    assert trial.film_tilt_share(field, gap) == pytest.approx(0.330, rel=0.15)


def test_the_film_operator_conserves_and_loses_only_at_the_edges(trial):
    """Its rows sum to the edge faces' outflow: no flux is made inside the base."""
    faces = trial.film_faces(4)
    cubes = np.random.default_rng(2).uniform(0.1, 2.0, 16)
    op = trial.film_operator(cubes, faces)
    np.testing.assert_allclose(op, op.T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(op.sum(axis=1), 2.0 * faces[2] * cubes, rtol=0, atol=1e-13)
    assert faces[2].sum() == 16  # 4 x 4 cells: 16 edge faces


def test_the_field_needs_the_models_own_law(trial, law):
    import dataclasses

    with pytest.raises(ValueError, match="alpha_x"):
        trial.PressureField(dataclasses.replace(law, alpha_x=0.1), None, field_film=False)


def test_a_level_base_has_no_heave_torque_and_the_laws_own_tilt_damping(trial, law, static):
    """At zero tilt the heave makes no torque (symmetry) and the local law's tilt torque is
    its heave, c(g_0); tilted, the heave makes one, in both."""
    local = trial.PressureField(law, None, field_film=False)
    field = trial.PressureField(law, static, field_film=True)
    for g0 in (0.0, 0.3, 1.0):
        c = float(suction_cutoff(g0, law="cubic", h=law.h))
        heave, torque, tilt = trial.tilted_response(local, g0, 0.0)
        assert heave == pytest.approx(c, rel=1e-12) and tilt == pytest.approx(c, rel=1e-12)
        assert abs(torque) < 1e-12
        assert abs(trial.tilted_response(field, g0, 0.0)[1]) < 1e-10
    for f in (local, field):
        assert abs(trial.tilted_response(f, 0.5, np.radians(0.5))[1]) > 1e-2
