"""MuJoCo 3D model of the vibration-driven hopper (SI units).

``hopper_mj.simulate(substrate="poppy", voltage_v=5.5, duration_s=0.3, seed=0)`` runs the
model and returns a :class:`Trajectory`; ``hopper_mj.build_model(**same keywords)`` returns
the compiled MjModel. Parameters: :class:`HopperParams`.
"""

__version__ = "0.1.0"

from hopper_mj.params import HopperParams  # noqa: E402
from hopper_mj.simulate import build_model, simulate  # noqa: E402
from hopper_mj.trajectory import Trajectory  # noqa: E402

__all__ = ["HopperParams", "Trajectory", "__version__", "build_model", "simulate"]
