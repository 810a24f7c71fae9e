"""The suction's pressure field (hopper_mj.physics.pressure_field) and the law that carries it:
closed forms and limits, the native law against the Python reference, and bad input."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hopper_mj.physics import aero, native
from hopper_mj.physics import model as hm
from hopper_mj.physics import pressure_field as pf
from hopper_mj.physics.params import HopperParams


def _x(n: int) -> np.ndarray:
    """The patches' x (units of the base's side), patch k = i n + j, i along x."""
    return np.repeat((np.arange(n) + 0.5) / n - 0.5, n)


def test_bed_resistance_is_symmetric_positive_definite_and_reciprocal():
    r = pf.bed_resistance(8)
    assert np.array_equal(r, r.T)
    assert np.linalg.eigvalsh(r).min() > 0
    c = pf.bed_conductance(8)
    np.testing.assert_allclose(c @ r, r.sum(axis=1).mean() * np.eye(64), atol=1e-12)


def test_bed_resistance_equals_the_trials_gmres_solve(load_benchmark):
    """The direct inversion of the map's kernel and bed_share_trial's GMRES on the FFT
    operator (its tolerance 1e-10) give the same matrix."""
    want = load_benchmark("pressure_field_trial").bed_resistance(0.0, n=4).real
    got = pf.bed_resistance(4)
    assert np.abs(got - want).max() < 1e-8 * np.abs(want).max()


def test_heave_at_contact_is_the_local_laws():
    """A uniform heave with every patch on the bed: the field's mean pressure is the law's
    (r_0 normalises it), though the pressure peaks in the middle (Darcy's sqrt profile)."""
    for n in (4, 8):
        p = pf.field_pressures(pf.bed_conductance(n), pf.film_scale(n), n, np.zeros(n * n),
                               np.ones(n * n))
        assert p.mean() == pytest.approx(1.0, abs=1e-12)
        assert p.max() > 1.2 * p.min()


def test_heave_far_above_is_the_films_one_over_s():
    """All gaps equal and large: the film dominates and r_1 makes its heave the law's 1/s;
    the bed's path adds the next order."""
    n = 8
    c, r1 = pf.bed_conductance(n), pf.film_scale(n)
    for s in (1e3, 1e5):
        p = pf.field_pressures(c, r1, n, np.full(n * n, s ** (1 / 3)), np.ones(n * n))
        assert p.mean() * s == pytest.approx(1.0, rel=10.0 / s)


def test_uniform_gaps_stay_within_four_percent_of_the_local_laws_heave():
    """In between, the bed's and the film's pressure profiles differ, so the field's heave
    at a uniform gap falls a little below the law's 1 / (1 + s): at most 4 % at s = 1."""
    n = 8
    c, r1 = pf.bed_conductance(n), pf.film_scale(n)
    for g in (0.1, 0.5, 1.0, 2.0):
        heave = pf.field_pressures(c, r1, n, np.full(n * n, g), np.ones(n * n)).mean()
        law = 1.0 / (1.0 + g**3)
        assert 0.95 * law < heave <= law * (1 + 1e-12)


def test_tilt_shares_converge_to_the_continuum():
    """Pitching at contact: the bed's share tends to 8/15 (Dyda's half-Laplacian on the
    disc, the square's within 1 %); the film's (all gaps large) to the square's 0.330
    from above, as the patches refine."""
    bed, film = [], []
    for n in (4, 8, 16):
        c, r1, x = pf.bed_conductance(n), pf.film_scale(n), _x(n)
        bed.append((x * np.linalg.solve(c, x)).sum() / (x * x).sum())
        gaps = np.full(n * n, 100.0)  # s = 1e6
        heave = pf.field_pressures(c, r1, n, gaps, np.ones(n * n)).mean()
        film.append((x * pf.field_pressures(c, r1, n, gaps, x)).sum() / (heave * (x * x).sum()))
    assert bed[1] == pytest.approx(0.541, abs=1e-3) and film[1] == pytest.approx(0.376, abs=1e-3)
    assert abs(bed[2] - 8 / 15) < abs(bed[1] - 8 / 15) < abs(bed[0] - 8 / 15) < 0.03
    assert film[0] > film[1] > film[2] > 0.330


def test_a_pitch_at_contact_draws_an_odd_field():
    """Odd speeds (a pitch about the centre) on a level base give odd pressures: no heave."""
    n = 8
    x = _x(n)
    p = pf.field_pressures(pf.bed_conductance(n), pf.film_scale(n), n, np.full(n * n, 0.7), x)
    assert abs(p.sum()) < 1e-13 * np.abs(p).sum()
    np.testing.assert_allclose(p.reshape(n, n), -p.reshape(n, n)[::-1], atol=1e-14)


def _near_bed_states(m: mujoco.MjModel, count: int, seed: int):
    """Random tilted, moving states of the free platform near, on and above the bed."""
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    for _ in range(count):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qvel[:] += rng.normal(scale=0.3, size=m.nv)
        q = d.qpos[3:7] + rng.normal(scale=0.05, size=4)
        d.qpos[3:7] = q / np.linalg.norm(q)
        d.qpos[2] += rng.uniform(-3e-4, 2e-3)
        mujoco.mj_forward(m, d)
        yield d


@pytest.mark.parametrize("kw", [dict(), dict(aero_patches=5, substrate="millet", voltage_v=3.0),
                                dict(aero_patches=8, alpha_x=0.0),
                                dict(bed="heightfield", bed_length_m=0.2, suction_model="field")])
def test_native_field_matches_the_python_law(kw):
    """The C law's Cholesky solve and the Python law's LU agree to rounding, and the AVX2 and
    plain C factorisations give the same bits (patch counts odd, a multiple of the lanes and
    not, with and without the drag, a heightfield)."""
    p = HopperParams(**kw)
    assert p.resolved_suction_model == "field"
    m = hm.build_model(p)
    law = aero.law_of(m)
    assert law is not None and law.field_conductance is not None
    np.testing.assert_array_equal(law.field_conductance,
                                  pf.bed_conductance(p.resolved_aero_patches))
    for d in _near_bed_states(m, 40, seed=5):
        status, force, torque = native.wrench(m, d)
        plain = native.wrench(m, d, simd=False)
        assert status == plain[0] == 1
        np.testing.assert_array_equal(np.concatenate([force, torque]), np.concatenate(plain[1:]))
        want = np.concatenate(aero.reference_wrench(m, d))
        got = np.concatenate([force, torque])
        assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()


def test_field_and_local_law_agree_on_a_level_heave_at_contact():
    """Both laws give the same suction for a level base heaving with every patch on the bed
    (the field's normalisation), and the field the bed's tilt share of the law's pitch
    damping there (the point of the field)."""
    forces = {}
    for model in ("field", "local"):
        law = aero.law_of(hm.build_model(HopperParams(suction_model=model, alpha_x=0.0)))
        assert law is not None
        at = np.array([0.0, 0.0, law.bed.height_m - 1e-3])  # every patch below the bed: gap 0
        _, heave = law.patch_forces(at, np.eye(3), np.array([0.0, 0.0, -0.2]), np.zeros(3))
        r, pitch = law.patch_forces(at, np.eye(3), np.zeros(3), np.array([0.0, 5.0, 0.0]))
        forces[model] = heave.sum(axis=1), np.cross(r.T, pitch.T).sum(axis=0)
    np.testing.assert_allclose(forces["field"][0], forces["local"][0], rtol=1e-12)
    assert forces["field"][0][2] > 0
    x = _x(6)
    share = (x * np.linalg.solve(pf.bed_conductance(6), x)).sum() / (x * x).sum()
    assert forces["field"][1][1] / forces["local"][1][1] == pytest.approx(share, rel=1e-12)
    assert share == pytest.approx(0.546, abs=1e-3)  # the bed's tilt share on 6 x 6 patches


def test_suction_model_defaults_and_bad_input():
    assert HopperParams().resolved_suction_model == "field"
    assert HopperParams(substrate="glass").resolved_suction_model == "local"
    assert HopperParams(cutoff="exp").resolved_suction_model == "local"
    assert HopperParams(bed="heightfield").resolved_suction_model == "local"
    with pytest.raises(ValueError, match="suction_model='nearby' is not one of 'field', 'local'"):
        HopperParams(suction_model="nearby")
    with pytest.raises(ValueError, match="suction_model='field' needs cutoff='cubic'"):
        HopperParams(suction_model="field", cutoff="exp")
    with pytest.raises(ValueError, match="suction_model='field' needs cutoff='cubic' and a "
                                         "granular bed.*glass"):
        HopperParams(suction_model="field", substrate="glass")
    with pytest.raises(ValueError, match="aero_patches=20 is more than the pressure field's 16"):
        HopperParams(aero_patches=20)
    assert HopperParams(aero_patches=20, suction_model="local").resolved_aero_patches == 20


def test_a_numeric_whose_field_does_not_fit_its_patches_is_refused():
    spec = hm.build_spec(HopperParams())
    data = np.array(spec.numeric(aero.NUMERIC_NAME).data)
    data[23] = 7  # a 7 x 7 grid for 6 x 6 patches
    spec.numeric(aero.NUMERIC_NAME).data = data.tolist()
    with pytest.raises(ValueError, match="the field needs 7\\^2 = 36 patches"):
        aero.AeroLaw.from_model(spec.compile())
