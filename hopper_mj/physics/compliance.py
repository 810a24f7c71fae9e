"""The bed under the base as a spring and a dashpot, and the MuJoCo solref that acts like them.

A rigid base of area L W on an elastic half-space (shear modulus G = rho V_s^2, Poisson
ratio nu, bulk density rho) is, for vertical motion, a spring k = 4 G r / (1 - nu) and a
dashpot c = 3.4 r^2 sqrt(rho G) / (1 - nu) (the dashpot is the radiation of waves into the
bed), r = sqrt(L W / pi): Lysmer's analog (Lysmer & Richart, J. Soil Mech. Found. Div. 92,
65 (1966); Richart, Hall & Woods, Vibrations of Soils and Foundations (1970), Ch. 7). Its
damping ratio zeta = c / (2 sqrt(k M)) = 0.425 / sqrt(b), b = (1 - nu) M / (4 rho r^3), does
not depend on G: a 1.4 g base on a 4 cm footprint (b = 0.036) is overdamped, zeta = 2.25.

On granular plane beds the model applies k and c themselves, shared over 8 x 8 points of the
base (the Winkler bed of :mod:`hopper_mj.physics.aero`, contact="winkler"). Elsewhere
(heightfields, contact="soft") MuJoCo's soft contact carries them through its solref:
MuJoCo's soft contact (Computation, "Solver parameters") moves the contact's normal
acceleration as a1 = (1 - d) a0 - d (b_mj v + k_mj x), b_mj = 2 / (dmax tc),
k_mj = d / (dmax^2 tc^2 zeta^2), d the impedance (solimp; 0.9 at these sub-mm depths). Its
free response is the spring-dashpot's when d b_mj = c / M and d k_mj = k / M:
tc = 2 (d / dmax) M / c and dampratio = zeta. (Only part of a sustained load reaches the
spring: 1 - d of it on one contact row, 0.028 on the base's four corner rows, as measured in
docs/contact_distribution.md; the Winkler bed has no impedance.)

Only V_s is uncertain. Near the free surface of a dry bed under gravity the pressure is
rho g r ~ 130 Pa, and the motor's load adds ~Gamma M g / (L W) ~ 800 Pa. Hardin & Richart's
sand data (J. Soil Mech. Found. Div. 89, 33 (1963): V_s ~ 200 m/s at 100 kPa, ~ p^(1/4))
and Hertzian effective-medium scaling (V ~ p^(1/6); Bonneau, Andreotti & Clement, Phys. Rev.
E 75, 016602 (2007)) extrapolate to 35-90 m/s for quartz sand. Seeds and meal are far
softer grains (E ~ 0.1-5 GPa against quartz's ~90 GPa; Mohsenin, Physical Properties of
Plant and Animal Materials (1986)), and Hertz contacts give V ~ E^(1/3): 4-35 m/s. Three
effects lower it further and none is in a uniform half-space: near jamming the shear
stiffness falls below the effective-medium value (Bonneau et al., Phys. Rev. Lett. 101,
118001 (2008)); the modulus vanishes at the free surface, where the light base presses
only ~9 Pa; and the base rests on its highest grains, whose Hertz contacts with the foam
(E ~ 5 MPa) are in series with the bed and about as stiff. We take V_s = 4-40 m/s and its
geometric centre, 12.6 m/s, as the default: tc = 4.5e-4 / 1.4e-4 / 4.5e-5 s, dampratio 2.25
at all of them. The earlier default, 5e-4 s (dampratio 2), sits at the soft end (3.6 m/s).
The paper's observation that the bed is barely disturbed (Sec. 2) says it stays below
yield, where elasticity holds. Solid plates (glass, sandpaper) are not derived: their
contact is the foam's, stiffer than a timestep resolves, and is set numerically.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hopper_core import airflow, paper
from hopper_core.validate import check_real

BED_POISSON_RATIO = 0.3
"""Poisson ratio of a dry granular bed (0.2-0.35; Richart, Hall & Woods 1970). Ours."""
BED_BULK_DENSITY_KG_M3 = paper.GRANULAR_DENSITY_KG_M3 * (1.0 - airflow.BED_POROSITY)
"""Grain density (Table 1: ~1 g/cm^3) times the solid fraction of a poured bed (0.6)."""
SHEAR_WAVE_SPEED_M_S = 12.6
"""Shear-wave speed V_s of the bed's top few cm: the centre of SHEAR_WAVE_SPEED_RANGE_M_S."""
SHEAR_WAVE_SPEED_RANGE_M_S = (4.0, 40.0)
"""Plausible V_s under this base (module docstring); the scorecard is shown across it."""
MUJOCO_IMPEDANCE = 0.9  # d = solimp dmin at depths << solimp width (1 mm): MuJoCo's default
MUJOCO_IMPEDANCE_MAX = 0.95  # solimp dmax, MuJoCo's default
SOLID_TIMECONST_S = 1.0e-4
"""Solid plates: the foam on glass is stiffer than this; numerical (between the bed's default
and stiff end, where docs/convergence.md checks the timestep rule)."""
SOLID_DAMPRATIO = 2.0  # solid plates: no bounce (DESIGN.md: dampratio >= 1.5-2 gives none)


@dataclass(frozen=True)
class BedContact:
    """The bed's spring k (N/m), dashpot c (N s/m), damping ratio and MuJoCo solref."""

    stiffness_n_m: float
    damping_n_s_m: float
    dampratio: float
    timeconst_s: float
    shear_damping_n_s_m: float  # Hall's horizontal dashpot (the Winkler bed's friction)


def lysmer_contact(*, length_m: float, width_m: float, mass_kg: float,
                   shear_wave_speed_m_s: float = SHEAR_WAVE_SPEED_M_S,
                   bulk_density_kg_m3: float = BED_BULK_DENSITY_KG_M3,
                   poisson_ratio: float = BED_POISSON_RATIO) -> BedContact:
    """Lysmer's spring and dashpot for this base, the MuJoCo (timeconst, dampratio), and
    Hall's horizontal dashpot c_t = 18.4 (1 - nu) r^2 sqrt(rho G) / (7 - 8 nu) (Richart,
    Hall & Woods 1970, Ch. 7)."""
    v_s = check_real("bed_shear_wave_speed_m_s", shear_wave_speed_m_s, lo=0, lo_open=True,
                     hi=1e3)
    r = math.sqrt(length_m * width_m / math.pi)
    g = bulk_density_kg_m3 * v_s**2
    k = 4.0 * g * r / (1.0 - poisson_ratio)
    c = 3.4 * r * r * math.sqrt(bulk_density_kg_m3 * g) / (1.0 - poisson_ratio)
    nu = poisson_ratio
    c_t = 18.4 * (1.0 - nu) * r * r * math.sqrt(bulk_density_kg_m3 * g) / (7.0 - 8.0 * nu)
    return BedContact(stiffness_n_m=k, damping_n_s_m=c, shear_damping_n_s_m=c_t,
                      dampratio=c / (2.0 * math.sqrt(k * mass_kg)),
                      timeconst_s=2.0 * (MUJOCO_IMPEDANCE / MUJOCO_IMPEDANCE_MAX) * mass_kg / c)
