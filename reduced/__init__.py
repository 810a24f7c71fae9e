"""The paper's 2D reduced-order model of the hopping mechanism (dimensionless).

Units: length A (recoil amplitude), time 1/omega, velocity A omega, Gamma = A omega^2 / g.
This package never imports hopper_mj.
"""

from reduced import metrics
from reduced.metrics import mean_speed_fit, trajectory_metrics
from reduced.params import CUTOFF_LAWS, ReducedParams, suction_cutoff
from reduced.physics import acceleration_parameter, alpha_z_from_slope

__all__ = [
    "CUTOFF_LAWS",
    "ReducedParams",
    "acceleration_parameter",
    "alpha_z_from_slope",
    "mean_speed_fit",
    "metrics",
    "suction_cutoff",
    "trajectory_metrics",
]
