"""MuJoCo 3D model of the vibration-driven hopper (SI units).

``hopper_mj.simulate(substrate="poppy", voltage_v=5.5, duration_s=0.3, seed=0)`` runs the
model and returns a :class:`Trajectory`; ``hopper_mj.build_model(**same keywords)`` returns
the compiled MjModel. Parameters: :class:`HopperParams`.
"""

__version__ = "0.1.0"

import sys as _sys  # noqa: E402

from hopper_mj.params import HopperParams  # noqa: E402
from hopper_mj.simulate import build_model, simulate  # noqa: E402
from hopper_mj.trajectory import Trajectory  # noqa: E402

# ``hopper_mj.simulate`` is the function (it shadows the submodule attribute); give it the
# module's table helpers so ``hopper_mj.simulate.substrate_table()`` works too.
# ``from hopper_mj.simulate import ...`` still imports from the module.
_simulate_module = _sys.modules["hopper_mj.simulate"]
for _name in ("substrate_table", "markdown_table", "tune_alpha_x", "run", "SIMULATE_KEYS"):
    setattr(simulate, _name, getattr(_simulate_module, _name))
del _name

__all__ = ["HopperParams", "Trajectory", "__version__", "build_model", "simulate"]
