"""Time a 100 x 100 (Gamma, alpha_z) grid of 25-period paper-scheme runs (d tau = 0.01).

Compares the vectorised sweep with a plain per-step Python loop of the same scheme (floats
and the math module) on a sample of the same points, prints both timings, the
per-trajectory ratio, and checks that both give the same speeds. Prints, never fails on time.

    .venv/bin/python benchmarks/bench_reduced_grid.py [--sample 20]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from reduced import ReducedParams, sweep
from reduced.integrate import n_steps_for, tau_grid
from reduced.metrics import speed_weights


def plain_loop_speed(p: ReducedParams, periods: float, dtau: float) -> float:
    """The paper scheme (semi-implicit, exp cutoff), one point, plain Python floats."""
    n = n_steps_for(periods, dtau)
    tau = tau_grid(n, dtau)
    w = speed_weights(tau)
    cos_t, sin_t = np.cos(tau + p.phi0).tolist(), np.sin(tau + p.phi0).tolist()
    x, z, vx, vz = 0.0, p.z0, p.vx0, p.vz0
    g, k, speed = -1.0 / p.gamma, -1.0 / p.h_m, w[0] * x
    for i in range(n):
        c = math.exp(z * k)
        vz += dtau * (g - p.alpha_z * vz * c + cos_t[i])
        vx += dtau * (sin_t[i] - p.alpha_x * vx * c)
        z += vz * dtau
        x += vx * dtau
        if z <= 0.0:
            z = 0.0
            if vz < 0.0:  # Eq. (du)
                m = p.mu_s * -vz
                vz = 0.0
                vx -= max(min(vx, m), -m)
        speed += w[i + 1] * x
    return speed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sample", type=int, default=20, help="points timed with the plain loop")
    ap.add_argument("--n", type=int, default=100, help="grid side")
    args = ap.parse_args()
    gammas = np.linspace(2.0, 100.0, args.n)
    alphas = np.linspace(0.0, 6.0, args.n)
    t0 = time.perf_counter()
    res = sweep({"gamma": gammas, "alpha_z": alphas}, periods=25, dtau=0.01)
    t_grid = time.perf_counter() - t0
    n_pts = res["speed_a_omega"].size
    rng = np.random.default_rng(0)
    pick = rng.choice(n_pts, size=min(args.sample, n_pts), replace=False)
    t0 = time.perf_counter()
    plain = [plain_loop_speed(res.points[i], 25, 0.01) for i in pick]
    t_plain = (time.perf_counter() - t0) / len(pick)
    fast = res["speed_a_omega"].ravel()[pick]
    diff = float(np.max(np.abs(np.array(plain) - fast)))
    per_traj = t_grid / n_pts
    print(f"grid {args.n} x {args.n} = {n_pts} trajectories, 25 periods, d tau 0.01")
    print(f"vectorised sweep : {t_grid:.3f} s total, {1e3 * per_traj:.3f} ms / trajectory")
    print(f"plain Python loop: {1e3 * t_plain:.1f} ms / trajectory ({len(pick)} sampled)")
    print(f"per-trajectory ratio: {t_plain / per_traj:.0f}x")
    print(f"max |speed difference| over the sample: {diff:.2e} A omega "
          f"({'same answers' if diff < 1e-9 else 'DIFFERENT'})")


if __name__ == "__main__":
    main()
