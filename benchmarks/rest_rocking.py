"""RK4's spurious rocking at rest on the Winkler bed, per timestep (the default's margin).

The bed's dashpots (Lysmer's c, Hall's c_t below Coulomb's limit) and the suction's are
explicit; past RK4's stability limit (2.785) on their joint decay rate
(model.decay_rates_1_s) the integrator rocks a platform that the physics keeps at rest,
until Coulomb's limit bounds it. This puts the free platform at rest on the bed (motor off,
the suction on), lets it settle for 0.3 s, then records the platform's angular speed at
every RK4 stage (the callback's calls) and at step ends for 200 steps. At rest both should
be ~0 and the bed's net force should carry the weight.

    python benchmarks/rest_rocking.py [--dt 2.5e-5 2.9e-5 ...] [--substrate cornmeal]
        [--voltage-v 3] [--motor-offset-mm 10]

Timesteps that the model's check refuses are built without it, to show what it refuses.
Prints the rate's range over the rotor's angle and small tilts, then one line per timestep.
"""

from __future__ import annotations

import argparse
import ctypes
from typing import Any

import mujoco
import numpy as np

from hopper_mj.physics import aero, native
from hopper_mj.physics import bed as hbed
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

SETTLE_S = 0.3  # the rotor, its drive off, has spun down by then
RECORD_STEPS = 200


def probe(timestep_s: float, **params: Any) -> dict[str, float]:
    """Largest angular speed (rad/s) at the RK4 stages and at step ends, the bed's decay
    rate x dt (with the suction's) and the bed's net vertical force over the weight, at rest
    on the model of ``params`` with this timestep."""
    p = HopperParams(timestep_s=timestep_s, **params)
    m = hbed.compile_spec(hm.build_spec(p))  # without build_model's check: see what it refuses
    native.verify(m, aero.reference_wrench)  # the C law is the Python law's, to rounding
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qvel[:] = 0.0
    d.ctrl[:] = 0.0
    law = aero.law_of(m)
    assert law is not None
    body = law.body_id
    stages: list[np.ndarray] = []

    library = native.library()

    def passive(mm: mujoco.MjModel, dd: mujoco.MjData) -> None:  # the native law, watched
        stages.append(dd.qvel[3:6].copy())
        library.hopper_aero_passive(ctypes.c_void_p(mm._address), ctypes.c_void_p(dd._address))

    ends = []
    mujoco.set_mjcb_passive(passive)
    try:
        for _ in range(round(SETTLE_S / timestep_s)):
            mujoco.mj_step(m, d)
        stages.clear()
        for _ in range(RECORD_STEPS):
            mujoco.mj_step(m, d)
            ends.append(d.qvel[3:6].copy())
    finally:
        mujoco.set_mjcb_passive(None)
    mujoco.mj_forward(m, d)
    fz = law.bed_net_force_n(d.xpos[body][None], d.xquat[body][None], d.qvel[None, 0:3],
                             d.qvel[None, 3:6])[0, 2]
    return {"rate_dt": hm.decay_rates_1_s(m)[1] * timestep_s,
            "stage_rad_s": float(np.abs(stages).max()),
            "end_rad_s": float(np.abs(ends).max()),
            "fz_over_weight": float(fz / (hm.total_mass_kg(m) * -m.opt.gravity[2]))}


ROTOR_ANGLES = 12  # rotor angles over a turn
TILTS_DEG = (-1.0, 1.0)  # roll and pitch about the start (O5's visible bound)


def pose_rates(**params: Any) -> tuple[float, float, float]:
    """The bed's decay rate (1/s) at the start keyframe, and its smallest and largest ratio
    to it over the rotor's angle (ROTOR_ANGLES a turn) and a roll or pitch of TILTS_DEG
    (every point touching): how far the start's rate stands for the run's."""
    m = hbed.compile_spec(hm.build_spec(HopperParams(**params)))
    start = m.key_qpos[0].copy()
    rotor = m.jnt_qposadr[-1]  # the rotor's hinge, the last joint
    at_start = hm.decay_rates_1_s(m)[1]
    ratios = []
    for angle in np.linspace(0.0, 2.0 * np.pi, ROTOR_ANGLES, endpoint=False):
        for axis in np.eye(3)[:2]:
            for tilt in (0.0, *TILTS_DEG):
                half = 0.5 * np.radians(tilt)
                turn = np.concatenate([[np.cos(half)], np.sin(half) * axis])
                m.key_qpos[0] = start
                m.key_qpos[0, rotor] += angle
                mujoco.mju_mulQuat(m.key_qpos[0, 3:7], start[3:7].copy(), turn)
                ratios.append(hm.decay_rates_1_s(m)[1] / at_start)
    return at_start, min(ratios), max(ratios)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt", type=float, nargs="+", help="timesteps (s); default: the "
                    "model's default and 1.9e-5, 2.9e-5, 3.4e-5, 4e-5 s")
    ap.add_argument("--substrate", default="poppy")
    ap.add_argument("--voltage-v", type=float, default=5.5)
    ap.add_argument("--motor-offset-mm", type=float, default=0.0)
    args = ap.parse_args(argv)
    params = {"substrate": args.substrate, "voltage_v": args.voltage_v,
              "motor_offset_m": (args.motor_offset_mm * 1e-3, 0.0)}
    default = hm.resolved_timestep_s(HopperParams(**params))
    dts = args.dt or sorted({1.9e-5, default, 2.9e-5, 3.4e-5, 4e-5})
    print(f"free platform at rest on {args.substrate} at {args.voltage_v:g} V (motor off, "
          f"suction on), motor offset {args.motor_offset_mm:g} mm; default dt {default:g} s; "
          f"the model refuses rate x dt >= {hm.RK4_STABILITY_LIMIT:g}")
    rate, low, high = pose_rates(**params)
    print(f"bed decay rate (with the suction's) at the start {rate:.4g} 1/s; over the rotor's "
          f"angle and +-1 deg of roll or pitch {low:.3f}-{high:.3f} of it (the default's margin "
          f"to RK4's limit: {1 / hm.WINKLER_RATE_FRACTION:.3f})")
    for dt in dts:
        r = probe(dt, **params)
        print(f"dt {dt:.3g} s: rate x dt {r['rate_dt']:.2f}; largest angular speed at the "
              f"RK4 stages {r['stage_rad_s']:.3g} rad/s, at step ends {r['end_rad_s']:.3g}; "
              f"bed Fz / weight {r['fz_over_weight']:.4f}", flush=True)


if __name__ == "__main__":
    main()
