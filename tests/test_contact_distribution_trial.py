"""benchmarks/contact_distribution_trial.py: Hall's rocking analog, the rest modes it measures
and the change it makes to MuJoCo's contact rows."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest


@pytest.fixture(scope="module")
def trial(load_benchmark):
    return load_benchmark("contact_distribution_trial")


@pytest.mark.parametrize("inertia", [1e-8, 1.5e-7, 3e-6])
def test_halfspace_rocking_damping_ratio_is_halls(trial, inertia):
    """c / (2 sqrt(k I)) = 0.15 / ((1 + B) sqrt(B)), B = 3 (1 - nu) I / (8 rho r^5)
    (Hall 1967, in Richart, Hall & Woods 1970, Ch. 7), and k grows as V_s^2, c as V_s."""
    from hopper_mj.physics import compliance
    length, width = 0.04, 0.03
    k, c = trial.halfspace_rocking(shear_wave_speed_m_s=10.0, length_m=length, width_m=width,
                                   inertia_kg_m2=inertia)
    rho, nu = compliance.BED_BULK_DENSITY_KG_M3, compliance.BED_POISSON_RATIO
    r = (width * length**3 / (3 * math.pi)) ** 0.25
    b = 3 * (1 - nu) * inertia / (8 * rho * r**5)
    assert c / (2 * math.sqrt(k * inertia)) == pytest.approx(0.15 / ((1 + b) * math.sqrt(b)),
                                                            rel=1e-12)
    k2, c2 = trial.halfspace_rocking(shear_wave_speed_m_s=20.0, length_m=length,
                                     width_m=width, inertia_kg_m2=inertia)
    assert (k2 / k, c2 / c) == pytest.approx((4.0, 2.0), rel=1e-12)


def test_roots_solve_the_quadratic(trial):
    for m, c, k in [(2.0, 10.0, 3.0), (1.0, 0.5, 4.0)]:  # over- and underdamped
        slow, fast = trial.roots(m, c, k)
        assert slow * fast == pytest.approx(k / m, rel=1e-12)
        assert slow + fast == pytest.approx(-c / m, rel=1e-12)
        assert slow.real >= fast.real


def test_reference_acceleration_is_mujocos(trial):
    """The formula the change rewrites a_ref with gives MuJoCo's own a_ref, moving state."""
    hop = trial.plugin_hopper("poppy", 5.5, 12.6)
    m, d = hop.model, hop.data
    checked = 0
    for _ in range(3000):
        mujoco.mj_step(m, d)
        mujoco.mj_forward(m, d)
        if d.ncon:
            rows = np.array([d.contact[i].efc_address for i in range(d.ncon)])
            x = d.efc_pos[rows] - d.efc_margin[rows]
            got = trial.reference_acceleration(d.efc_KBIP[rows], x, d.efc_vel[rows])
            np.testing.assert_allclose(got, d.efc_aref[rows], rtol=1e-12, atol=0)
            checked += 1
    assert checked > 10


def test_rest_modes_rocking_like_heave_and_the_change_gives_the_halfspace(trial):
    """MuJoCo's acceleration-space contact rocks the base at heave's rates; the heave is
    Lysmer's (slow root within 1 %); the change installed gives Hall's rocking roots and
    leaves heave alone."""
    mo = trial.rest_modes(12.6)
    assert mo["mj_pitch"][0].real == pytest.approx(mo["mj_heave"][0].real, rel=0.01)
    assert mo["mj_heave"][0].real == pytest.approx(mo["lysmer_heave"][0].real, rel=0.01)
    assert mo["halfspace_pitch"][0].real < 2.5 * mo["mj_pitch"][0].real  # 3x faster
    ch = trial.rest_modes(12.6, trial.ContactChange(full=trial.halfspace_scales(mo)))
    for got, want in zip(ch["mj_pitch"], mo["halfspace_pitch"], strict=True):
        assert got.real == pytest.approx(want.real, rel=1e-3)
    for got, want in zip(ch["mj_heave"], mo["mj_heave"], strict=True):
        assert got.real == pytest.approx(want.real, rel=1e-6)


def test_duration_is_checked(trial, capsys):
    with pytest.raises(SystemExit):
        trial.main(["--duration-s", "0.05"])
    assert "--duration-s 0.05" in capsys.readouterr().err



def test_set_impedance_keeps_lysmers_free_heave_and_passes_more_load(trial):
    """At d = 0.5 the stopped base heaves with Lysmer's roots (the solref found from the
    measured heave), and more of a sustained load reaches the spring than at the default
    (where the four corner rows hold ~97 % of it rigidly)."""
    mo = trial.rest_modes(12.6, impedance=0.5)
    for got, want in zip(mo["mj_heave"], mo["lysmer_heave"], strict=True):
        assert got.real == pytest.approx(want.real, rel=1e-3)
    default = trial.load_sinkage_ratio(12.6, None)
    soft = trial.load_sinkage_ratio(12.6, 0.5)
    assert 0.0 < default < 0.1 < soft < 1.0
    with pytest.raises(ValueError, match="impedance=1.5"):
        trial.set_impedance(None, None, 1.5)

