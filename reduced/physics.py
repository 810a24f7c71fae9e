"""Every derived number of the paper's Secs. 2-3, recomputed from Tables 1 and 2 (SI).

Inputs come from :mod:`reduced.paper`; :func:`paper_table` lists each recomputed value
beside the value the paper states. Where the text and its own formulas disagree, the
formula (checked from first principles) wins; see docs/paper_discrepancies.md.
"""

from __future__ import annotations

import math

from reduced.paper import (
    BLOCK_OUTER_DIAMETER_M,
    GRAVITY_M_S2,
)
from reduced.validate import check_real


def angular_frequency(frequency_hz: float) -> float:
    """omega = 2 pi f, rad/s (the paper's "omega = f/(2 pi)" in Sec. 2 is a typo)."""
    return 2.0 * math.pi * check_real("frequency_hz", frequency_hz, lo=0.0, lo_open=True)


def acceleration_parameter(amplitude_m: float, frequency_hz: float,
                           gravity_m_s2: float = GRAVITY_M_S2) -> float:
    """Gamma = A omega^2 / g, Eq. (Froude), with omega = 2 pi f."""
    a = check_real("amplitude_m", amplitude_m, lo=0.0, lo_open=True)
    g = check_real("gravity_m_s2", gravity_m_s2, lo=0.0, lo_open=True)
    return a * angular_frequency(frequency_hz) ** 2 / g


def alpha_z_from_slope(slope_m_s_pa: float, *, length_m: float, mass_kg: float,
                       frequency_hz: float,
                       block_outer_diameter_m: float = BLOCK_OUTER_DIAMETER_M) -> float:
    """alpha_z = (1/(2S)) (L/d_o) L^2/(M omega), Eq. (alphaz_meas) first line, SI.

    S is the measured air-velocity-per-pressure slope (m s^-1 Pa^-1, Table 2 converted), L
    the platform side, M the mechanism mass, omega = 2 pi f, d_o the annular block's outer
    diameter. alpha_z scales as 1/f (the paper's scaling line writes f/12000 rpm).
    """
    s = check_real("slope_m_s_pa", slope_m_s_pa, lo=0.0, lo_open=True)
    length = check_real("length_m", length_m, lo=0.0, lo_open=True)
    m = check_real("mass_kg", mass_kg, lo=0.0, lo_open=True)
    d_o = check_real("block_outer_diameter_m", block_outer_diameter_m, lo=0.0, lo_open=True)
    return (1.0 / (2.0 * s)) * (length / d_o) * length**2 / (m * angular_frequency(frequency_hz))
