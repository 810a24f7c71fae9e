"""What is simulated: the parameters, the MjSpec model, the beds and the suction law."""

# mujoco first, whole: importing it runs this package's "mujoco.plugins" entry point
# (native.autoload), which imports native and aero; they must not be half-imported then.
import mujoco  # noqa: F401
