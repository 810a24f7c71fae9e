"""The paper's 2D reduced-order model of the hopping mechanism (dimensionless).

Units: length A (recoil amplitude), time 1/omega, velocity A omega, Gamma = A omega^2 / g.
This package never imports hopper_mj.
"""

from reduced import metrics
from reduced.fit import fit_alpha_x
from reduced.integrate import Trajectory, impact_friction, mean_speed, simulate
from reduced.metrics import mean_speed_fit, trajectory_metrics
from reduced.params import CUTOFF_LAWS, ReducedParams, suction_cutoff
from reduced.physics import acceleration_parameter, alpha_z_from_slope
from reduced.sweep import SweepResult, grid_points, sweep

__all__ = [
    "CUTOFF_LAWS",
    "ReducedParams",
    "SweepResult",
    "Trajectory",
    "acceleration_parameter",
    "alpha_z_from_slope",
    "fit_alpha_x",
    "grid_points",
    "impact_friction",
    "mean_speed",
    "mean_speed_fit",
    "metrics",
    "simulate",
    "suction_cutoff",
    "sweep",
    "trajectory_metrics",
]
