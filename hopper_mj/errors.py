"""The typed errors of hopper_mj, in one place. Each message says what to change."""


class HopperError(Exception):
    """Base class of every hopper_mj error that is not a plain bad argument."""


class SimulationDiverged(HopperError):
    """The MuJoCo state went non-finite, or MuJoCo raised an instability warning.

    ``time_s`` is the simulation time at which it was detected.
    """

    def __init__(self, message: str, *, time_s: float):
        super().__init__(message)
        self.time_s = time_s


class RenderBackendUnavailable(HopperError):
    """Neither EGL nor OSMesa could make an off-screen OpenGL context."""


class NativeCallbackUnavailable(HopperError):
    """The compiled suction callback could not be built, loaded or verified."""
