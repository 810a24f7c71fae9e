"""The suction's coefficients from the air's paths (hopper_core.airflow): closed forms."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from hopper_core import airflow, paper
from hopper_core.estimates import alpha_z_from_slope, angular_frequency, permeability_m2
from hopper_core.suction import suction_cutoff

BASE = dict(length_m=0.04, width_m=0.04, mass_kg=1.4e-3, frequency_hz=285.0,
            amplitude_m=0.3e-3, thickness_m=5e-3)


def _reynolds_beta(a: float, b: float, n: int = 80) -> float:
    """beta from a finite-difference solution of lap(p) = 1, p = 0 on the edges:
    F = 12 mu z' / z^3 * |int p| = beta mu a^3 b z' / z^3."""
    hx, hy = a / (n + 1), b / (n + 1)
    d2 = lambda m, h: sp.diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(m, m)) / h**2  # noqa: E731
    lap = sp.kronsum(d2(n, hx), d2(n, hy), format="csc")
    p = spla.spsolve(lap, np.ones(n * n))
    return 12.0 * abs(p.sum()) * hx * hy / (a**3 * b)


@pytest.mark.parametrize("a, b", [(0.04, 0.04), (0.02, 0.04)])
def test_squeeze_film_beta_solves_the_reynolds_equation(a, b):
    # the finite-difference error is O(h^2): 80 cells give ~1e-3
    assert airflow.squeeze_film_beta(a / b) == pytest.approx(_reynolds_beta(a, b), rel=2e-3)


def test_squeeze_film_beta_limits():
    assert airflow.squeeze_film_beta(1.0) == pytest.approx(0.4217, abs=1e-4)  # Griffin 1966
    assert airflow.squeeze_film_beta(1e-4) == pytest.approx(1.0, rel=2e-3)  # a long strip


def test_film_alpha_and_its_vents():
    kw = {k: BASE[k] for k in ("length_m", "width_m", "mass_kg", "frequency_hz",
                               "amplitude_m")}
    one = airflow.film_alpha(**kw)
    want = (0.42173 * paper.AIR_DYNAMIC_VISCOSITY_PA_S * 0.04**4
            / (1.4e-3 * angular_frequency(285.0) * 0.3e-3**3))
    assert one == pytest.approx(want, rel=1e-4)
    assert airflow.film_alpha(vents_per_side=4, **kw) == pytest.approx(one / 16, rel=1e-12)


def test_pipe_alpha_is_hagen_poiseuille():
    mu, r, t, area = paper.AIR_DYNAMIC_VISCOSITY_PA_S, 0.5e-3, 5e-3, 1.6e-3
    dp = 8 * mu * t * (area * 1.0) / (9 * math.pi * r**4)  # 9 pipes carry area x 1 m/s
    force = area * dp
    want = force / (1.4e-3 * angular_frequency(285.0) * 1.0)
    got = airflow.pipe_alpha(holes=9, hole_diameter_m=2 * r, length_m=t, area_m2=area,
                             mass_kg=1.4e-3, frequency_hz=285.0)
    assert got == pytest.approx(want, rel=1e-12)


def test_bed_compressibility_limits():
    kappa, depth, f = 2.7e-11, 5e-3, 285.0
    stiff = airflow.bed_compressibility_factor(kappa_m2=kappa, depth_m=depth, frequency_hz=f,
                                               ambient_pressure_pa=1e9)
    assert stiff == pytest.approx(1.0, abs=1e-6)  # incompressible: Darcy's quasi-static law
    p = 1.0  # omega tau >> 1: the half-space's damping, Re(1/q) = 1/sqrt(2 omega tau)
    tau = airflow.BED_POROSITY * paper.AIR_DYNAMIC_VISCOSITY_PA_S * depth**2 / (kappa * p)
    got = airflow.bed_compressibility_factor(kappa_m2=kappa, depth_m=depth, frequency_hz=f,
                                             ambient_pressure_pa=p)
    assert got == pytest.approx(1.0 / math.sqrt(2 * angular_frequency(f) * tau), rel=1e-9)


def test_paths_add_like_resistors_and_give_eq_z3():
    c = airflow.suction_coefficients(substrate="poppy", **BASE)
    z = np.linspace(0.0, 6.0, 61)
    resistors = 1.0 / (1.0 / c.alpha_bed + z**3 / c.alpha_film)
    assert c.alpha_0 * suction_cutoff(z, law="cubic", h=c.h) == pytest.approx(resistors,
                                                                            rel=1e-12)
    measured = alpha_z_from_slope(paper.substrate("poppy").slope_m_s_pa, length_m=0.04,
                                  mass_kg=1.4e-3, frequency_hz=285.0)
    assert c.alpha_bed == pytest.approx(measured, rel=5e-3)  # 1 atm: ~ Eq. (alphaz_meas)
    assert c.alpha_pipes == math.inf and c.roughness == 0.0
    with pytest.raises(ValueError, match="base_holes_per_side=2 on substrate='poppy'"):
        airflow.suction_coefficients(substrate="poppy", base_holes_per_side=2, **BASE)


def test_glass_holes_and_vacuum():
    glass = airflow.suction_coefficients(substrate="glass", **BASE)
    zr = 100e-6 / 0.3e-3
    assert glass.alpha_bed == math.inf
    assert glass.alpha_0 == pytest.approx(glass.alpha_film / zr**3, rel=1e-12)
    assert glass.h == pytest.approx(zr, rel=1e-12)  # the film down to the roughness gap
    holed = airflow.suction_coefficients(substrate="glass", base_holes_per_side=4, **BASE)
    f, pipes = holed.alpha_film, holed.alpha_pipes
    # the edges' film in parallel with the pipes in series with the film between the holes
    network = 1.0 / (zr**3 / f + 1.0 / (pipes + f / (16 * zr**3)))
    assert holed.alpha_0 == pytest.approx(network, rel=1e-12)
    assert holed.alpha_0 < glass.alpha_0 / 10  # 16 holes of 1 mm vent it
    vac = airflow.suction_coefficients(substrate="poppy", ambient_pressure_pa=1013.25, **BASE)
    atm = airflow.suction_coefficients(substrate="poppy", **BASE)
    assert vac.alpha_bed < 0.3 * atm.alpha_bed  # the pore gas cannot follow the motor
    assert vac.alpha_film == atm.alpha_film  # viscosity does not depend on pressure
    plate = airflow.suction_coefficients(substrate="perforated", **BASE)
    assert plate.alpha_0 < 0.1 * atm.alpha_0  # its 64 holes of 2 mm


def test_the_slope_factor_scales_the_beds_darcy_path_only():
    """S times f: Eq. (alphaz_meas) gives alpha_bed ~ 1/S times the pore gas's share at the
    permeability f kappa; the film and a solid plate keep theirs."""
    def share(bed: str, f: float) -> float:
        return airflow.bed_compressibility_factor(
            kappa_m2=permeability_m2(f * paper.substrate(bed).slope_m_s_pa),
            depth_m=airflow.BED_PRESSURE_DEPTH_FRACTION * BASE["length_m"],
            frequency_hz=BASE["frequency_hz"], ambient_pressure_pa=airflow.AMBIENT_PRESSURE_PA)

    for bed, f in itertools.product(("cornmeal", "millet"), (0.85, 1.15)):
        one = airflow.suction_coefficients(substrate=bed, **BASE)
        c = airflow.suction_coefficients(substrate=bed, slope_factor=f, **BASE)
        assert c.alpha_bed * f / share(bed, f) == pytest.approx(one.alpha_bed / share(bed, 1.0),
                                                                rel=1e-12)
        assert c.alpha_film == one.alpha_film
        glass = airflow.suction_coefficients(substrate="glass", slope_factor=f, **BASE)
        assert glass == airflow.suction_coefficients(substrate="glass", **BASE)
    with pytest.raises(ValueError, match="slope_factor=0"):
        airflow.suction_coefficients(substrate="millet", slope_factor=0.0, **BASE)
