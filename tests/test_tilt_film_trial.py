"""benchmarks/tilt_film_trial.py: its tilt shares and the split of the suction it scales."""

from __future__ import annotations

import numpy as np
import pytest

import hopper_mj
from hopper_mj.physics import aero
from hopper_mj.physics.params import LOCAL_LAW_MODEL, HopperParams


def test_path_factor_runs_from_the_beds_share_at_contact_to_the_films_far_above(
        load_benchmark):
    t = load_benchmark("tilt_film_trial")
    gap = np.array([0.0, 0.1, 0.545, 2.0, 50.0])
    f = t.path_factor(gap, 0.545, 0.63, 0.33)
    assert f[0] == pytest.approx(0.63, rel=1e-12) and f[-1] == pytest.approx(0.33, rel=1e-5)
    assert np.all(np.diff(f) < 0)  # the film's share takes over as the gap opens
    # at z = h the two paths are equal in the law: the harmonic mean of the shares
    assert f[2] == pytest.approx(2.0 / (1 / 0.63 + 1 / 0.33), rel=1e-12)
    assert t.path_factor(gap, 0.545, 1.0, 1.0) == pytest.approx(np.ones(5), rel=1e-15)


def test_film_share_is_the_reynolds_tilt_mode_over_the_local_laws(load_benchmark):
    """beta_film = 12 kappa_t / kappa_z: 1/5 for a long strip (T = mu W L^5 theta' /
    (60 z^3) against the local law's mu W L^5 theta' / (12 z^3)); a square's is larger."""
    t = load_benchmark("tilt_film_trial")
    kz, kt = load_benchmark("air_inertia_trial").square_integrals()
    beta = 12.0 * kt / kz
    assert 0.2 < beta < 1.0 and beta == pytest.approx(0.330, abs=2e-3)
    assert t.BETA_BED == pytest.approx(8.0 / 15.0, rel=1e-15)


def test_the_laws_patch_forces_split_into_translations_and_rotations_part():
    """The trial scales the rotation's part alone: the law is linear in the velocity, so the
    forces at (v, w) are those at (v, 0) plus those at (0, w), on a tilted base near the bed."""
    hop = hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW_MODEL),
                           seed=0)
    law = aero.law_of(hop.model)
    assert law is not None
    ang = np.radians(1.5)
    xmat = np.array([[np.cos(ang), 0, np.sin(ang)], [0, 1, 0], [-np.sin(ang), 0, np.cos(ang)]])
    xpos = np.array([0.0, 0.0, law.bed.height_m + 2.5e-3 + 1e-4])
    v, w = np.array([0.2, 0.01, -0.1]), np.array([0.3, -2.0, 0.1])
    _, full = law.patch_forces(xpos, xmat, v, w)
    _, lin = law.patch_forces(xpos, xmat, v, np.zeros(3))
    _, rot = law.patch_forces(xpos, xmat, np.zeros(3), w)
    assert np.abs(rot).max() > 1e-3 * np.abs(full).max()
    np.testing.assert_allclose(lin + rot, full, rtol=0, atol=1e-15 * np.abs(full).max())


def test_a_share_by_gap_is_each_sides_uniform_share_where_it_holds(load_benchmark):
    """ShareByGap gives ``below`` up to its gap and ``above`` past it; with one share on both
    sides its wrench is the uniform share's, and split at a gap it is the uniform shares'
    on each side's patches (tested by the sum of the two splits)."""
    import mujoco

    t = load_benchmark("tilt_film_trial")
    split = t.ShareByGap(1.0, 0.5, 0.2)
    np.testing.assert_array_equal(split.factor(np.array([-0.1, 0.0, 0.2, 0.21, 3.0])),
                                  [1.0, 1.0, 1.0, 0.5,
                                   0.5])
    hop = hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW_MODEL),
                           seed=0)
    m, d = hop.model, hop.data
    law = aero.law_of(m)
    assert law is not None
    d.qpos[3:7] = [np.cos(0.01), 0.0, np.sin(0.01), 0.0]  # pitched 1.15 deg: gaps differ
    d.qvel[:6] = [0.1, 0.0, -0.05, 0.2, -3.0, 0.1]
    mujoco.mj_forward(m, d)

    def wrench(beta) -> np.ndarray:
        d.qfrc_applied[:] = 0.0
        t.scale_rotation_part(law, m, d, beta)
        return d.qfrc_applied[:6].copy()

    uniform = wrench(0.5)
    assert np.abs(uniform).max() > 1e-5
    np.testing.assert_allclose(wrench(t.ShareByGap(0.5, 0.5, 0.3)), uniform, rtol=1e-12)
    gap_a = 0.3
    low, high = wrench(t.ShareByGap(0.5, 1.0, gap_a)), wrench(t.ShareByGap(1.0, 0.5, gap_a))
    assert np.abs(low).max() > 1e-3 * np.abs(uniform).max()
    assert np.abs(high).max() > 1e-3 * np.abs(uniform).max()
    np.testing.assert_allclose(low + high, uniform, rtol=0, atol=1e-12 * np.abs(uniform).max())


def _half_laplacian(f, x0: float, y0: float) -> float:
    """(-Delta)^(1/2) f at (x0, y0) in the plane: (1 / 2 pi) int (f(x) - f(y)) / |x - y|^3,
    symmetrised about x so the integrand is finite; f vanishes beyond radius 1."""
    from scipy import integrate

    def g(rho: float, phi: float) -> float:
        ex, ey = np.cos(phi), np.sin(phi)
        return (2 * f(x0, y0) - f(x0 + rho * ex, y0 + rho * ey)
                - f(x0 - rho * ex, y0 - rho * ey)) / (2 * rho**2)

    near, _ = integrate.dblquad(g, 0, 2 * np.pi, 0, 3, epsabs=1e-8, epsrel=1e-8)
    return (near + f(x0, y0) * 2 * np.pi / 3) / (2 * np.pi)  # + the tail beyond rho = 3


def test_beds_tilt_share_from_the_half_laplacian_on_a_disc(load_benchmark):
    """beta_bed = 8/15: the pressures (R^2 - r^2)^(1/2) and x (R^2 - r^2)^(1/2) have
    half-Laplacians pi/2 and 3 pi x/4 in the unit disc (checked here by quadrature, away
    from the centre), so heave's and tilt's pressures per inflow are their reciprocals; the
    tilt torque over the local law's (heave's mean pressure times int x^2) is 8/15."""
    t = load_benchmark("tilt_film_trial")

    def heave(x, y):
        return np.sqrt(np.maximum(1.0 - x * x - y * y, 0.0))

    def tilt(x, y):
        return x * heave(x, y)

    assert _half_laplacian(heave, 0.3, 0.2) == pytest.approx(np.pi / 2, rel=1e-6)
    assert _half_laplacian(tilt, 0.3, 0.2) == pytest.approx(3 * np.pi / 4 * 0.3, rel=1e-6)
    force = 2 * np.pi / 3 / (np.pi / 2)  # int heave dA / (pi / 2) = 4/3
    torque = np.pi * 2 / 15 / (3 * np.pi / 4)  # int x tilt dA = pi int r^3 (1-r^2)^.5 dr
    assert torque / (force / np.pi * np.pi / 4) == pytest.approx(t.BETA_BED, rel=1e-12)


def test_pitch_dashpots_are_the_laws_and_the_beds_torques_per_pitch_rate(load_benchmark):
    """D_law and D_bed against the law's own forces: a level base at the bed (gap 0, so the
    cutoff is 1) pitching at 1 rad/s feels -D_law from the suction; pressed 0.1 mm into the
    bed, the pitch rate adds -D_bed to the bed's torque (the springs' part cancels), and the
    bed's horizontal dashpot c_t on the underside's swing, -c_t sum w_j z_j^2."""
    t = load_benchmark("tilt_film_trial")
    d_law, d_bed = t.pitch_dashpots("poppy", 5.5)
    law = aero.law_of(hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5,
                                                    **LOCAL_LAW_MODEL)).model)
    assert law is not None and law.winkler is not None and law.alpha_x == 0.0
    eye, w = np.eye(3), np.array([0.0, 1.0, 0.0])
    base = np.array([0.0, 0.0, law.bed.height_m - law.patch_pos_m[0, 2]])
    r, f = law.patch_forces(base, eye, np.zeros(3), w)
    assert np.cross(r.T, f.T).sum(axis=0)[1] == pytest.approx(-d_law, rel=1e-12)
    pressed = base - [0.0, 0.0, 1e-4]
    torques = [np.cross(*law.bed_forces(pressed, eye, np.zeros(3), s * w)).sum(axis=0)[1]
               for s in (0.0, 1e-3)]
    pts = law.winkler.points
    swing = law.winkler.shear_damping_n_s_m * float(pts[:, 3] @ pts[:, 2] ** 2)
    assert (torques[1] - torques[0]) / 1e-3 == pytest.approx(-d_bed - swing, rel=1e-9)
    assert d_law > 0 and d_bed > 0


def test_markdown_writes_both_tables_and_the_dashpots(load_benchmark):
    t = load_benchmark("tilt_film_trial")
    seed = {"speed_cm_s": 28.61, "period1_periods": 544, "period1_max_apex_a": 1.694,
            "period2_periods": 2, "hops_per_period": 0.994, "tilt_deg": 0.604}
    rows = [{"case": "poppy 5.5 V", "beta": (t.BETA_BED, 0.33), "seeds": [seed, seed]}]
    scan = [{"case": "poppy 5.5 V", "beta": 0.7, "seeds": [seed]}]
    text = t.markdown(rows, scan, {"poppy 5.5 V": (5.8e-4, 2.45e-3)}, 0.33, 2.0, "cmd")
    assert "Generated by `cmd`" in text and '"by path"' in text
    assert "| poppy 5.5 V | by path (0.533 bed, 0.33 film) | 28.6/28.6 | 544/544 |" in text
    first, second = text.split("## The share the flat gallop needs")
    assert "| poppy 5.5 V | 0.7 | 28.6 | 544 | 1.69 | 2 | 0.99 | 0.60 |" in second
    assert "D_law = 0.00058" in second and "0.7 |" not in first
