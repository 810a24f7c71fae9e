"""RK4's spurious rocking at rest on the Winkler bed, per timestep (the default's margin).

The bed's dashpot is explicit; past rate x dt ~2 (RK4's real interval ends at 2.785) the
integrator holds a rocking cycle that the physics does not have. This puts the free platform
at rest on the default bed (motor off, no suction), lets it settle for 0.3 s, then records the
platform's angular speed at every RK4 stage (the callback's calls) and at step ends for 200
steps. At rest both should be ~0; the bed's net force should carry the weight.

    python benchmarks/rest_rocking.py [--dt 1.9e-5 2.9e-5 ...]

The timesteps beyond model.WINKLER_DAMPING_LIMIT are run with the check lifted, to show what
it refuses. Prints one line per timestep.
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np

from hopper_mj.physics import aero
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

SETTLE_S = 0.3  # the rotor, its drive off, has spun down by then
RECORD_STEPS = 200


def probe(timestep_s: float) -> dict[str, float]:
    """Largest angular speed (rad/s) at the RK4 stages and at step ends, the bed dashpot's
    rate x dt and the bed's net vertical force over the weight, at rest."""
    p = HopperParams(timestep_s=timestep_s, alpha_z=0.0, alpha_x=0.0)
    limit = hm.WINKLER_DAMPING_LIMIT
    hm.WINKLER_DAMPING_LIMIT = float("inf")  # build what the check refuses, to see it
    try:
        m = hm.build_model(p)
    finally:
        hm.WINKLER_DAMPING_LIMIT = limit
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qvel[:] = 0.0
    d.ctrl[:] = 0.0
    law = aero.law_of(m)
    assert law is not None
    body = law.body_id
    stages: list[np.ndarray] = []

    def passive(mm: mujoco.MjModel, dd: mujoco.MjData) -> None:
        stages.append(dd.qvel[3:6].copy())
        f, t = law.wrench(mm, dd)
        mujoco.mj_applyFT(mm, dd, f, t, dd.xpos[body], body, dd.qfrc_passive)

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


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = hm.resolved_timestep_s(HopperParams())
    ap.add_argument("--dt", type=float, nargs="+",
                    default=sorted({1.9e-5, default, 3.4e-5, 4e-5}))
    args = ap.parse_args(argv)
    print(f"free platform at rest on the default bed (V_s "
          f"{HopperParams().bed_shear_wave_speed_m_s:g} m/s), default dt {default:g} s; "
          f"the model refuses rate x dt >= {hm.WINKLER_DAMPING_LIMIT:g}")
    for dt in args.dt:
        r = probe(dt)
        print(f"dt {dt:.3g} s: rate x dt {r['rate_dt']:.2f}; largest angular speed at the "
              f"RK4 stages {r['stage_rad_s']:.3g} rad/s, at step ends {r['end_rad_s']:.3g}; "
              f"bed Fz / weight {r['fz_over_weight']:.4f}", flush=True)


if __name__ == "__main__":
    main()
