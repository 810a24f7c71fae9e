"""benchmarks/air_inertia_trial.py: its added-mass coefficients against Fourier series."""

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
