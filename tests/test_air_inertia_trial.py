"""benchmarks/air_inertia_trial.py: its added-mass coefficients against Fourier series, and
the masses and forces it adds; trial_common's command line."""

from __future__ import annotations

import numpy as np
import pytest


def _series(source_x_moment: bool, terms: int = 1500) -> float:
    """-int g u over the unit square with del^2 u = g, u = 0 on the edges, g = 1 or x - 1/2:
    sum over sine modes of f_mn^2 / (4 pi^2 (m^2 + n^2)), f_mn = 4 int int g sin sin."""
    k = np.arange(1, terms + 1, dtype=float)
    odd = k % 2 == 1
    one = np.where(odd, 2.0 / (k * np.pi), 0.0)  # int_0^1 sin(k pi s) ds
    x_mode = np.where(odd, 0.0, -1.0 / (k * np.pi))  # int_0^1 (s - 1/2) sin(k pi s) ds
    fm = x_mode if source_x_moment else one
    f = 4.0 * fm[:, None] * one[None, :]
    return float(np.sum(f**2 / (4.0 * np.pi**2 * (k[:, None] ** 2 + k[None, :] ** 2))))


def test_square_integrals_match_their_fourier_series(load_benchmark):
    kz, kt = load_benchmark("air_inertia_trial").square_integrals()
    assert kz == pytest.approx(_series(False), rel=2e-3)
    assert kt == pytest.approx(_series(True), rel=2e-3)
    # a quarter of the square's torsion constant, 0.140577 a^4 (Timoshenko & Goodier)
    assert kz == pytest.approx(0.140577 / 4, rel=2e-3)


def test_added_air_sets_lubrications_masses_and_kirchhoffs_velocity_forces(load_benchmark):
    """AddedAir at a gap g: armature m_a = kz / (g + g_0) on z and I_a = kt / (g + g_0) on
    roll and pitch; the forces (m_a' vz^2 - I_a' w^2) / 2 on z and I_a' vz w on the tilts
    (primes: kz and kt over (g + g_0)^2); none below the bed; nothing at strength 0."""
    import hopper_mj
    from hopper_mj.physics.params import LOCAL_LAW_MODEL, HopperParams

    t = load_benchmark("air_inertia_trial")
    p = HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW_MODEL)
    hop = hopper_mj.Hopper(p, seed=0)
    m, d = hop.model, hop.data
    base = m.dof_armature.copy()
    kappa = t.square_integrals(60)
    air = t.AddedAir(p, m, 1.0, 0.5, kappa)
    assert air.kz == pytest.approx(kappa[0] * t.AIR_DENSITY_KG_M3 * 0.04**4, rel=1e-12)
    assert air.kt == pytest.approx(kappa[1] * t.AIR_DENSITY_KG_M3 * 0.04**6, rel=1e-12)
    d.qvel[:] = 0.0
    d.qvel[[t.DOF_Z, t.DOF_ROLL, t.DOF_PITCH]] = (-0.2, 3.0, -5.0)
    d.qfrc_applied[:] = 0.0
    gap = 2.0 * p.amplitude_m
    air.apply(m, d, gap)
    g = gap + 0.5 * p.amplitude_m
    assert m.dof_armature[t.DOF_Z] == pytest.approx(base[t.DOF_Z] + air.kz / g, rel=1e-12)
    assert m.dof_armature[t.DOF_PITCH] == pytest.approx(base[t.DOF_PITCH] + air.kt / g)
    f = d.qfrc_applied
    assert f[t.DOF_Z] == pytest.approx(0.5 * (air.kz * 0.04 - air.kt * 34.0) / g**2, rel=1e-12)
    assert f[t.DOF_ROLL] == pytest.approx(air.kt * -0.2 * 3.0 / g**2, rel=1e-12)
    assert f[t.DOF_PITCH] == pytest.approx(air.kt * -0.2 * -5.0 / g**2, rel=1e-12)
    assert np.count_nonzero(f) == 3
    d.qfrc_applied[:] = 0.0
    air.apply(m, d, -1e-5)  # pressed into the bed: the floor's masses, no velocity forces
    assert not d.qfrc_applied.any()
    assert m.dof_armature[t.DOF_Z] == pytest.approx(base[t.DOF_Z] + air.kz / (0.5 * p.amplitude_m))
    m.dof_armature[:] = base  # AddedAir keeps the armature it was made on
    none = t.AddedAir(p, m, 0.0, 0.5, kappa)
    none.apply(m, d, gap)
    assert not d.qfrc_applied.any() and np.array_equal(m.dof_armature, base)


def test_trial_commands_name_their_flags(load_benchmark):
    common = load_benchmark("trial_common")
    assert (common.command_line("tilt_film_trial", "docs/x.md", "--air-inertia")
            == "python benchmarks/tilt_film_trial.py --air-inertia --out docs/x.md")
    assert common.command_line("tilt_film_trial", None) == "python benchmarks/tilt_film_trial.py"
    args = common.parse_args("doc line\n", ["--air-inertia"], {"--air-inertia": "help"})
    assert args.air_inertia is True and args.duration_s == 2.0
    assert common.parse_args("doc\n", [], {"--air-inertia": "help"}).air_inertia is False
