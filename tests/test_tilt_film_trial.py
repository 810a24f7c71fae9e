"""benchmarks/tilt_film_trial.py: its tilt shares and the split of the suction it scales."""

from __future__ import annotations

import numpy as np
import pytest

import hopper_mj
from hopper_mj.physics import aero
from hopper_mj.physics.params import HopperParams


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
    hop = hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5), seed=0)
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
