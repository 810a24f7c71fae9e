"""Calibrating alpha_x (Eq. ax) of the 3D model to the paper's measured speed (Sec. 4.1):
30 cm/s on poppy seeds at 5.5 V, as the paper tuned its 2D model."""

from __future__ import annotations

import math
from typing import Any

from hopper_core import paper
from hopper_mj.engine.runner import simulate

MEASURED_SPEED_A_OMEGA = paper.MEASURED_SPEED_POPPY_5V5_M_S / (
    paper.RECOIL_AMPLITUDE_M * 2 * math.pi * paper.FREQUENCY_AT_VOLTAGE_HZ[5.5])
"""The paper's 30 cm/s on poppy seeds at 5.5 V in units of A omega (0.558)."""


def tune_alpha_x(target_speed_a_omega: float = MEASURED_SPEED_A_OMEGA, *, lo: float = 0.0,
                 hi: float = 0.4,
                 iterations: int = 7, duration_s: float = 2.0, seed: int = 0,
                 **params: Any) -> tuple[float, list[tuple[float, float]]]:
    """Bisect alpha_x so the speed (A omega) meets the target (default poppy, 5.5 V).

    Assumes the speed falls with alpha_x between ``lo`` and ``hi`` (checked at the ends).
    Returns (alpha_x, [(alpha_x, speed), ...] of every run). Where even ``lo`` is slower
    than the target, the drag can only slow it further: the fit is ``lo``, its bound.
    """
    base = {"substrate": "poppy", "voltage_v": 5.5, **params}

    def speed(ax: float) -> float:
        t = simulate(alpha_x=ax, duration_s=duration_s, seed=seed, **base)
        return float(t.metrics()["speed_a_omega"])

    hist = [(lo, speed(lo))]
    if hist[0][1] < target_speed_a_omega:
        return lo, hist
    hist.append((hi, speed(hi)))
    if not (hist[0][1] >= target_speed_a_omega >= hist[1][1]):
        raise ValueError(f"target speed {target_speed_a_omega} is not bracketed by alpha_x in "
                         f"[{lo}, {hi}] (speeds {hist[0][1]:.3f}, {hist[1][1]:.3f})")
    a, b = lo, hi
    for _ in range(iterations):
        mid = 0.5 * (a + b)
        s = speed(mid)
        hist.append((mid, s))
        a, b = (mid, b) if s > target_speed_a_omega else (a, mid)
    return 0.5 * (a + b), hist
