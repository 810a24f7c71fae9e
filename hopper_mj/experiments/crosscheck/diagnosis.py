"""Why MuJoCo's hard contact converges slowly and biased: the suspects, one at a time.

MuJoCo's velocity-level hard contact (contact="hard") at (Gamma, alpha_z, alpha_x) =
(12, 3, 0) with each suspect removed: the suction acting on the patches pressed into the
contact (aero off), the flywheel servo's reaction (a 100x stiffer flywheel), the box's four
corner contacts (one sphere under the centre), the contact activating only at zero distance
(speculative contacts), and the friction cone itself (mu = 0, against the 2D model at
mu_s = 0); and the rigid contact. For each: the speed against the reduced model's, the
lift-off phase, and the normal speed with which the base leaves the bed after a touchdown
(the rigid model's is 0). A module-level
point function, run as a stored sweep by the cross-check report.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

import reduced
from hopper_core.validate import check_choice
from hopper_mj.engine.runner import run as run_mujoco
from hopper_mj.experiments.crosscheck.mapping import (
    MECHANISM_FREQUENCY_HZ,
    TWO_PI,
    hopper_params_for,
)
from hopper_mj.experiments.crosscheck.points import (
    TRANSIENT_PERIODS,
    contact_settings,
    mujoco_metrics,
    reduced_metrics,
)
from hopper_mj.physics import model as hm
from reduced import ReducedParams

POINT = (12.0, 3.0, 0.0)
STEPS_PER_PERIOD = 700
VARIANTS = ("hard", "no suction", "stiff flywheel", "one contact point", "speculative",
            "frictionless", "rigid")
PROBE_RADIUS_M = 0.2e-3  # the single contact sphere of "one contact point"


def _model(variant: str, rp: ReducedParams) -> tuple[Any, mujoco.MjModel]:
    contact = "rigid" if variant == "rigid" else "hard"
    dt = 1.0 / (STEPS_PER_PERIOD * MECHANISM_FREQUENCY_HZ)
    hp = hopper_params_for(rp, **contact_settings(contact, timestep_s=dt),
                           aero=variant != "no suction")
    spec = hm.build_spec(hp)
    if variant == "stiff flywheel":
        spec.joint(hm.HINGE).armature *= 100
    if variant == "speculative":
        spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SPECULATIVE)
    if variant == "one contact point":
        base = spec.geom(hm.BASE)
        base.contype = base.conaffinity = 0
        spec.body(hm.PLATFORM).add_geom(
            name="probe", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[PROBE_RADIUS_M, 0, 0],
            pos=[0, 0, -0.5 * hp.platform_thickness_m + PROBE_RADIUS_M], mass=0, density=0,
            friction=[hp.mu, 0, 0], condim=3, solref=list(base.solref),
            solimp=list(base.solimp))
    m = spec.compile()
    k = m.key(hm.KEYFRAME).id
    aw = hp.amplitude_m * hp.omega_rad_s
    m.key_qvel[k, 0], m.key_qvel[k, 1] = rp.vx0 * aw, rp.vz0 * aw
    return hp, m


def variant_point(*, variant: str, periods: float = 150.0) -> dict[str, Any]:
    """One variant at :data:`POINT`: speed, lift-off phase and the mean normal speed (A omega)
    of the last 20 departures from the bed after the transient."""
    check_choice("variant", variant, VARIANTS)
    g, az, ax = POINT
    rp = ReducedParams(gamma=g, alpha_z=az, alpha_x=ax,
                       mu_s=0.0 if variant == "frictionless" else 0.7)
    hp, m = _model(variant, rp)
    ref = reduced_metrics(reduced.simulate(rp, periods=periods, method="events"))
    traj = run_mujoco(hp, duration_s=periods / hp.resolved_frequency_hz, seed=None, model=m,
                      sample_hz=1.0 / hm.resolved_timestep_s(hp))
    met = mujoco_metrics(traj)
    aw = hp.amplitude_m * hp.omega_rad_s
    on = traj.in_contact & (traj.tau > TWO_PI * TRANSIENT_PERIODS)
    leave = np.flatnonzero(on[:-1] & ~on[1:]) + 1
    exit_vz = traj.vel_m_s[leave[-20:], 2] / aw
    return {"speed_a_omega": met["speed_a_omega"], "liftoff_phase_rad": met["liftoff_phase_rad"],
            "touchdown_interval": met["touchdown_interval"],
            "exit_normal_speed_a_omega": float(exit_vz.mean()) if leave.size else math.nan,
            "reference_speed_a_omega": ref["speed_a_omega"],
            "reference_liftoff_phase_rad": ref["liftoff_phase_rad"]}
