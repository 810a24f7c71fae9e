"""The suction's two coefficients from the paths air takes to refill the gap (Sec. 3, extended).

When the base (sides a <= b) at height z rises at z', the gap's volume grows at a b z' per
second and air refills it through paths in parallel, each a resistance alpha (force per
velocity, in the paper's units M omega): the bed (Darcy flow; Table 2's slope S, Eq.
alphaz_meas), the gap itself out to the edges (the squeeze film), and holes through the
base or the bed's plate (Poiseuille pipes in series with the film between the holes). The
film's resistance falls as z^-3: incompressible Reynolds equation for a rectangular plate
(Griffin, Richardson & Yamanami 1966), F = beta(a/b) mu a^3 b z' / z^3, beta = 0.4217 for a
square; so without holes

    1/alpha(z) = 1/alpha_bed + z^3 / alpha_film,    z in units of A,

which is Eq. (z3), alpha(z) = alpha_0 / (1 + (z/h)^3), with h^3 = alpha_film / alpha_0: the
cutoff height is derived, not fitted. On the paper's beds h is 0.70 of Eq. (barhPP)'s h_PP
(a scaling estimate with 12 where the plate's film has 8 beta = 3.4, and alpha_z from Eq.
alphaz_meas). On an impermeable plate the film never closes below the base's roughness
z_r (z^3 -> z^3 + z_r^3) and holes add the path 1/(alpha_pipe + alpha_film / (n^2 s)),
s = z^3 + z_r^3 (the film between n x n holes is n^2 times weaker: Bao & Yang, Sens.
Actuators A 136, 3 (2007)); alpha_0 is the network at z = 0 and the tail the edges' film, so
the one law (Eq. z3) holds at both ends. Derivation, sources, limits: models/README.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from hopper_core import paper
from hopper_core.estimates import alpha_z_from_slope, angular_frequency, permeability_m2
from hopper_core.validate import check_int, check_real

AMBIENT_PRESSURE_PA = 101325.0
"""Sea-level air pressure; the paper's vacuum run is at 1/100 of it (Sec. 2.1)."""
BED_POROSITY = 0.4
"""Void fraction of a poured bed of near-spherical grains (random loose packing, solid
fraction ~0.6: Onoda & Liniger, Phys. Rev. Lett. 64, 2727 (1990)). Ours, not the paper's."""
BED_PRESSURE_DEPTH_FRACTION = 1.0 / 8.0
"""Depth of the bed the suction's pressure reaches, per base length: Eq. (alphaz),
alpha_z = (mu/kappa) L^3/(8 M omega), is p = mu z' (L/8) / kappa."""
PERFORATED_PLATE = {"hole_diameter_m": 2.0e-3, "hole_pitch_m": 5.0e-3, "thickness_m": 1.0e-3}
"""The "solid plate containing holes" of Sec. 2.1 (not described there): a standard
perforated sheet, 2 mm holes on a 5 mm square pitch (13 % open), 1 mm thick. Ours."""
FILM_SERIES_TERMS = 200  # odd terms per index of the rectangular squeeze-film series


@lru_cache(maxsize=64)
def squeeze_film_beta(aspect: float) -> float:
    """beta(a/b) of the squeeze film F = beta mu a^3 b z' / z^3 of an a x b plate (a <= b).

    The double series of the Reynolds equation with p = 0 on the edges: beta =
    (768/pi^6) sum over odd m, n of 1/(m^2 n^2 (m^2 + (a/b)^2 n^2)); 0.4217 for a square,
    1 for a long strip (Griffin, Richardson & Yamanami, J. Basic Eng. 88, 451 (1966)).
    """
    r = check_real("aspect", aspect, lo=0.0, hi=1.0)
    k = np.arange(1, 2 * FILM_SERIES_TERMS, 2, dtype=float)
    m2, n2 = np.meshgrid(k * k, k * k, indexing="ij")
    return float(768.0 / math.pi**6 * np.sum(1.0 / (m2 * n2 * (m2 + r * r * n2))))


def film_alpha(*, length_m: float, width_m: float, mass_kg: float, frequency_hz: float,
               amplitude_m: float, vents_per_side: int = 1,
               mu_pa_s: float = paper.AIR_DYNAMIC_VISCOSITY_PA_S) -> float:
    """alpha_film: the squeeze film's alpha at z = A (alpha_gap(z) = alpha_film / z^3).

    ``vents_per_side`` n > 1: holes on an n x n lattice vent the film, which then acts in
    n^2 cells of (a/n) x (b/n) each: the force falls n^2-fold (Bao & Yang, Sens. Actuators A
    136, 3 (2007), perforated plates).
    """
    a, b = sorted((check_real("length_m", length_m, lo=0, lo_open=True),
                   check_real("width_m", width_m, lo=0, lo_open=True)))
    n = check_int("vents_per_side", vents_per_side, lo=1)
    beta = squeeze_film_beta(a / b)
    return (beta * mu_pa_s * a**3 * b / n**2
            / (mass_kg * angular_frequency(frequency_hz) * amplitude_m**3))


def pipe_alpha(*, holes: int, hole_diameter_m: float, length_m: float, area_m2: float,
               mass_kg: float, frequency_hz: float,
               mu_pa_s: float = paper.AIR_DYNAMIC_VISCOSITY_PA_S) -> float:
    """alpha of ``holes`` Poiseuille pipes of ``length_m`` in parallel venting ``area_m2``.

    G = holes pi r^4 / (8 mu length) (m^3 s^-1 Pa^-1), F = area p = area^2 z' / G, so
    alpha = area^2 / (G M omega).
    """
    r = 0.5 * hole_diameter_m
    g = holes * math.pi * r**4 / (8.0 * mu_pa_s * length_m)
    return area_m2**2 / (g * mass_kg * angular_frequency(frequency_hz))


def bed_compressibility_factor(*, kappa_m2: float, depth_m: float, frequency_hz: float,
                               ambient_pressure_pa: float, porosity: float = BED_POROSITY,
                               mu_pa_s: float = paper.AIR_DYNAMIC_VISCOSITY_PA_S) -> float:
    """Re[tanh(q)/q], q^2 = i omega tau: the share of the bed's Darcy damping left at omega.

    The pore gas of a layer ``depth_m`` deep diffuses pressure with D = kappa p / (phi mu)
    (isothermal), in tau = depth^2 / D; its impedance is the quasi-static one times
    tanh(q)/q, whose real part is the damping. ~1 at 1 atm (omega tau ~ 0.1); 0.2 at 1/100
    atm on poppy seeds, where the gas cannot follow the motor and stores what it does not
    dissipate (that elastic part is left out).
    """
    p = check_real("ambient_pressure_pa", ambient_pressure_pa, lo=0, lo_open=True)
    tau = porosity * mu_pa_s * depth_m**2 / (kappa_m2 * p)
    q = np.sqrt(1j * angular_frequency(frequency_hz) * tau)
    return float((np.tanh(q) / q).real)


@dataclass(frozen=True)
class SuctionCoefficients:
    """alpha(z) = alpha_0 / (1 + (z/h)^3), Eq. (z3), and the paths it is made of (units of
    A; inf: a path that is not there)."""

    alpha_0: float
    h: float
    alpha_bed: float  # through the bed (inf on an impermeable plate)
    alpha_pipes: float  # the holes' Poiseuille resistance (inf without holes)
    vents_per_side: int  # n: the holes' lattice (1 without holes)
    roughness: float  # z_r / A on an impermeable plate, else 0
    alpha_film: float  # the edges' film at z = A: alpha_gap(z) = alpha_film / z^3


def suction_coefficients(*, substrate: str, length_m: float, width_m: float, mass_kg: float,
                         frequency_hz: float, amplitude_m: float, thickness_m: float,
                         base_holes_per_side: int = 0, base_hole_diameter_m: float = 1e-3,
                         base_roughness_m: float = 100e-6,
                         ambient_pressure_pa: float = AMBIENT_PRESSURE_PA,
                         slope_factor: float = 1.0) -> SuctionCoefficients:
    """The suction of this base on this bed: alpha_0 and h of Eq. (z3), from the paths above.

    Beds whose air flows through them (``Substrate.air_path == "bed"``) take alpha_bed from
    Table 2's S times ``slope_factor`` (the paper puts +-15 % on S; Eq. alphaz_meas) times
    :func:`bed_compressibility_factor`; there the measured S already holds the paths between
    the grain tops, and holes in the base are refused. An impermeable plate ("gap", glass:
    Table 2's S is of a 0.1 mm spacer, not of a base on it) has the film down to
    ``base_roughness_m``; a perforated plate ("holes") adds its holes
    (:data:`PERFORATED_PLATE`); ``base_holes_per_side`` n > 0 pokes n x n holes of
    ``base_hole_diameter_m`` through the base's ``thickness_m``.
    """
    s = paper.substrate(substrate)
    area = length_m * width_m
    common: dict[str, float] = {"mass_kg": mass_kg, "frequency_hz": frequency_hz}
    alpha_film = film_alpha(length_m=length_m, width_m=width_m, amplitude_m=amplitude_m,
                            mass_kg=mass_kg, frequency_hz=frequency_hz)
    if s.air_path == "bed":
        if base_holes_per_side:
            raise ValueError(f"base_holes_per_side={base_holes_per_side!r} on substrate="
                             f"{substrate!r}: holes in the base are modelled on solid plates "
                             "(glass, perforated); on a granular bed Table 2's S holds the "
                             "paths between the grain tops; use 0")
        slope = s.slope_m_s_pa * check_real("slope_factor", slope_factor, lo=0, lo_open=True)
        kappa = permeability_m2(slope)
        alpha_bed = alpha_z_from_slope(slope, length_m=length_m, **common)
        alpha_bed *= bed_compressibility_factor(
            kappa_m2=kappa, depth_m=BED_PRESSURE_DEPTH_FRACTION * length_m,
            frequency_hz=frequency_hz, ambient_pressure_pa=ambient_pressure_pa)
        return SuctionCoefficients(alpha_0=alpha_bed, h=(alpha_film / alpha_bed) ** (1 / 3),
                                   alpha_bed=alpha_bed, alpha_pipes=math.inf,
                                   vents_per_side=1, roughness=0.0, alpha_film=alpha_film)
    vents, conductance = 1, 0.0  # holes per side; the pipes' 1 / alpha, summed
    if base_holes_per_side > 0:
        vents = base_holes_per_side
        conductance += 1.0 / pipe_alpha(holes=base_holes_per_side**2,
                                        hole_diameter_m=base_hole_diameter_m,
                                        length_m=thickness_m, area_m2=area, **common)
    if s.air_path == "holes":
        plate = PERFORATED_PLATE
        per_side = max(1, round(min(length_m, width_m) / plate["hole_pitch_m"]))
        vents = max(vents, per_side)
        conductance += 1.0 / pipe_alpha(holes=per_side**2,
                                        hole_diameter_m=plate["hole_diameter_m"],
                                        length_m=plate["thickness_m"], area_m2=area, **common)
    z_r = base_roughness_m / amplitude_m
    inverse = z_r**3 / alpha_film  # the edges' film at z = 0
    if conductance > 0:
        inverse += 1.0 / (1.0 / conductance + alpha_film / (vents**2 * z_r**3))
    alpha_0 = 1.0 / inverse
    return SuctionCoefficients(alpha_0=alpha_0, h=(alpha_film / alpha_0) ** (1.0 / 3.0),
                               alpha_bed=math.inf,
                               alpha_pipes=1.0 / conductance if conductance else math.inf,
                               vents_per_side=vents, roughness=z_r, alpha_film=alpha_film)
