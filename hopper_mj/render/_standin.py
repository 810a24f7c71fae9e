"""A stand-in mechanism and trajectory with the names and fields of hopper_mj's contract.

Tests and the render benchmark use it where a real simulation would be slow or beside the
point (the pictures' geometry, the backends, the encoders). It is not physics: the motion
is a prescribed forward drift plus the recoil circle, with the platform lifting off for
half of each motor period. Names: body "platform" (free joint "root"), box geom "base",
body "motor", body "rotor" (hinge "rotor_hinge"), site "led", geom "led_lamp", plane "bed".
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

BASE_HALF_M = (0.02, 0.02, 0.0025)  # 4 x 4 x 0.5 cm foam platform
MOTOR_RADIUS_M = 0.005
MOTOR_HALF_LENGTH_M = 0.0015
LED_OFFSET_M = (0.012, -0.0205, 0.001)  # LED on the platform's -y face, from its centre
LED_LAMP_RADIUS_M = 0.0006


def standin_spec() -> mujoco.MjSpec:
    """The stand-in mechanism on a plane bed, as an MjSpec."""
    spec = mujoco.MjSpec()
    spec.modelname = "hopper_standin"
    wb = spec.worldbody
    wb.add_light(pos=(0, -0.3, 0.5), dir=(0, 0.5, -1), castshadow=True)
    wb.add_geom(name="bed", type=mujoco.mjtGeom.mjGEOM_PLANE, size=(2, 2, 0.01),
                rgba=(0.5, 0.5, 0.5, 1))
    plat = wb.add_body(name="platform", pos=(0, 0, BASE_HALF_M[2]))
    plat.add_freejoint(name="root")
    plat.add_geom(name="base", type=mujoco.mjtGeom.mjGEOM_BOX, size=BASE_HALF_M,
                  rgba=(0.95, 0.6, 0.65, 1), mass=0.5e-3)
    motor = plat.add_body(name="motor", pos=(0, 0, BASE_HALF_M[2] + MOTOR_RADIUS_M))
    motor.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                   size=(MOTOR_RADIUS_M, MOTOR_HALF_LENGTH_M, 0),
                   quat=(0.7071068, 0.7071068, 0, 0), rgba=(0.75, 0.75, 0.78, 1), mass=0.8e-3)
    rotor = motor.add_body(name="rotor")
    rotor.add_joint(name="rotor_hinge", type=mujoco.mjtJoint.mjJNT_HINGE, axis=(0, 1, 0))
    rotor.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=(0.001, 0, 0), pos=(0.002, 0, 0),
                   rgba=(0.3, 0.3, 0.3, 1), mass=0.1e-3)
    plat.add_site(name="led", pos=LED_OFFSET_M, size=(0.0005, 0, 0))
    plat.add_geom(name="led_lamp", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                  size=(LED_LAMP_RADIUS_M, 0, 0),
                  pos=LED_OFFSET_M, contype=0, conaffinity=0, mass=1e-6)
    return spec


def standin_model() -> mujoco.MjModel:
    """Compile the stand-in mechanism on a plane bed."""
    return standin_spec().compile()


@dataclass(frozen=True)
class StandinParams:
    frequency_hz: float = 285.0
    amplitude_m: float = 0.3e-3
    substrate: str = "poppy"
    speed_m_s: float = 0.3


@dataclass
class StandinTrajectory:
    """Arrays as hopper_mj.simulate returns them; see the module docstring for the motion."""

    time_s: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    led_pos_m: np.ndarray
    platform_pos_m: np.ndarray
    gap_m: np.ndarray
    params: StandinParams

    def model(self) -> mujoco.MjModel:
        return standin_model()

    def spec(self) -> mujoco.MjSpec:
        return standin_spec()

    def metrics(self) -> dict[str, float]:
        return {"speed_cm_s": self.params.speed_m_s * 100}


def standin_trajectory(duration_s: float = 0.2, sample_hz: float = 20000.0,
                       params: StandinParams | None = None) -> StandinTrajectory:
    """A prescribed hop: drift at speed_m_s, recoil circle of amplitude_m, lift-off."""
    p = params or StandinParams()
    t = np.arange(int(round(duration_s * sample_hz)) + 1) / sample_hz
    w = 2 * np.pi * p.frequency_hz
    a = p.amplitude_m
    x = p.speed_m_s * t + a * np.sin(w * t)
    gap = 1.5 * a * np.maximum(0.0, np.sin(w * t))
    z = BASE_HALF_M[2] + gap
    n = t.size
    model = standin_model()
    qpos = np.zeros((n, model.nq))
    qpos[:, 0], qpos[:, 2], qpos[:, 3], qpos[:, 7] = x, z, 1.0, w * t
    qvel = np.zeros((n, model.nv))
    qvel[:, 0], qvel[:, 6] = np.gradient(x, t), w
    plat = np.stack([x, np.zeros(n), z], axis=1)
    return StandinTrajectory(
        time_s=t, qpos=qpos, qvel=qvel,
        led_pos_m=plat + np.asarray(LED_OFFSET_M), platform_pos_m=plat, gap_m=gap, params=p,
    )
