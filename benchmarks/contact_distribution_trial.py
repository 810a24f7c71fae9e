"""Where the bed holds the base, and whether that sets the gait (issue 12: a trial, not the model)

    .venv/bin/python benchmarks/contact_distribution_trial.py [--duration-s 2] [--out FILE.md]

Issue 12 lists "the distribution of the contact over the base" among the candidates for what
keeps the platform flat and sets the gait. The plane bed touches the box-shaped base at its
corners (MuJoCo's box-plane collision: one contact per corner below the surface), each with
the bed's solref. MuJoCo's soft contact sets a reference acceleration per contact row,
a_ref = -B v - K d x (Computation, "Solver parameters"), so every rigid mode of the base in
full contact relaxes alike: rocking at heave's rates, whatever the corners' lever arms. An
elastic half-space does not: a rigid base rocks on it with Hall's analog, spring
k_psi = 8 G r^3 / (3 (1 - nu)) and dashpot c_psi = 0.8 r^4 sqrt(rho G) / ((1 - nu) (1 + B)),
B = 3 (1 - nu) I_psi / (8 rho r^5), r = (W L^3 / (3 pi))^(1/4) (Hall 1967, in Richart, Hall &
Woods, Vibrations of Soils and Foundations (1970), Ch. 7), against Lysmer's heave analog that
sets the bed's solref (hopper_mj/physics/compliance.py). The trial measures three things:

1. At rest (rotor stopped, no suction) the roots of the base's heave and rocking on the bed:
   MuJoCo's as one-dof oscillators along the rigid heave and the pitch about the underside's
   centre, from d(qacc)/d(qpos, qvel) by central differences (MuJoCo's mjd_transitionFD
   refuses RK4), against the two analogs' m s^2 + c s + k = 0 (m = M, and I_psi: the mass
   matrix along that pitch).
2. At 5.5 V, how the bed holds the base: the share of the recorded steps with 0 to 4 corners
   in contact, across the V_s scan of docs/validation.md and at the stiff end.
3. Whether the contact's distribution makes the paper's once-a-period gallop (O2), in two
   changes made in ``mjcb_control``, which MuJoCo calls after the rows' a_ref are computed
   and before the constraint solve:
   - full contact (four corners): the rocking part of the corners' penetrations x_i - mean
     and velocities v_i - mean scaled by s_k and s_b, chosen so that the rocking roots at
     rest become the half-space's (checked by redoing step 1 with the change installed);
   - landing on an edge or a corner (one to three corners): every row's K scaled by s_k and
     B by s_b, from 1/4 to 4 (an edge's contact strip has its own, unknown impedance).
Free joint, seed 0, the plane bed, the suction by the engine plugin "hopper.suction". The
gait is measured as the air-inertia trial does (events from the contact's presence).
"""

from __future__ import annotations

import math
import time
from typing import Any

import mujoco
import numpy as np
from trial_common import finish, parse_args, step_gait

import hopper_mj
from hopper_mj.engine.trajectory import TRANSIENT_TAU
from hopper_mj.experiments.gait_scans import SHEAR_WAVE_SPEEDS_M_S
from hopper_mj.experiments.observe import o2_holds
from hopper_mj.physics import bed as hbed
from hopper_mj.physics import compliance, native
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

REST_SETTLE_S = 0.8  # the stopped platform settles (slowest root: 220 1/s at the soft end)
DOF_Z, DOF_PITCH = 2, 4  # the free joint's world z and body-frame y rate
V_S_M_S = (compliance.SHEAR_WAVE_SPEED_RANGE_M_S[0], compliance.SHEAR_WAVE_SPEED_M_S,
           compliance.SHEAR_WAVE_SPEED_RANGE_M_S[1])  # the rest modes: ends and centre
CENSUS_V_S_M_S = SHEAR_WAVE_SPEEDS_M_S + (compliance.SHEAR_WAVE_SPEED_RANGE_M_S[1],)
"""The census: the V_s scan of docs/validation.md, and the stiff end."""
EDGE_SCALES: tuple[tuple[float, float], ...] = ((4.0, 1.0), (0.25, 1.0), (1.0, 4.0),
                                                (1.0, 0.25))  # (s_k, s_b) on edge landings


def halfspace_rocking(*, shear_wave_speed_m_s: float, length_m: float, width_m: float,
                      inertia_kg_m2: float) -> tuple[float, float]:
    """Hall's rocking analog (N m/rad, N m s/rad) of a rigid L x W base rocking about its
    W-long axis with moment of inertia I_psi on the bed's elastic half-space."""
    rho, nu = compliance.BED_BULK_DENSITY_KG_M3, compliance.BED_POISSON_RATIO
    g = rho * shear_wave_speed_m_s**2
    r = (width_m * length_m**3 / (3.0 * math.pi)) ** 0.25
    b = 3.0 * (1.0 - nu) * inertia_kg_m2 / (8.0 * rho * r**5)
    k = 8.0 * g * r**3 / (3.0 * (1.0 - nu))
    c = 0.8 * r**4 * math.sqrt(rho * g) / ((1.0 - nu) * (1.0 + b))
    return k, c


def roots(mass: float, damping: float, stiffness: float) -> tuple[complex, complex]:
    """The slow and the fast root of mass s^2 + damping s + stiffness = 0 (1/s; a complex
    pair if underdamped)."""
    disc = complex(damping**2 - 4.0 * mass * stiffness)
    return ((-damping + disc**0.5) / (2.0 * mass), (-damping - disc**0.5) / (2.0 * mass))


def reference_acceleration(kbip: np.ndarray, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """MuJoCo's a_ref of contact rows, -B v - K d x, from their efc_KBIP rows, penetrations
    x (efc_pos - efc_margin) and velocities v."""
    return -kbip[:, 1] * v - kbip[:, 0] * kbip[:, 2] * x


class ContactChange:
    """The trial's change to the bed's contact rows, as ``mjcb_control``: (s_k, s_b) on the
    rocking part in full contact, and on K and B when one to three corners touch. (1, 1)
    leaves every a_ref as MuJoCo computed it."""

    def __init__(self, full: tuple[float, float] = (1.0, 1.0),
                 edge: tuple[float, float] = (1.0, 1.0)):
        self.full, self.edge = full, edge

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        n = d.ncon
        if n == 0 or (n == 4 and self.full == (1.0, 1.0)) or (n < 4 and self.edge == (1.0, 1.0)):
            return
        rows = np.array([d.contact[i].efc_address for i in range(n)])  # the normal rows
        kbip = d.efc_KBIP[rows].copy()
        x = d.efc_pos[rows] - d.efc_margin[rows]
        v = d.efc_vel[rows]
        if n == 4:
            sk, sb = self.full
            x = x.mean() + sk * (x - x.mean())
            v = v.mean() + sb * (v - v.mean())
        else:
            kbip[:, 0] *= self.edge[0]
            kbip[:, 1] *= self.edge[1]
        d.efc_aref[rows] = reference_acceleration(kbip, x, v)


def plugin_hopper(substrate: str, voltage_v: float, v_s: float, seed: int | None = 0
                  ) -> hopper_mj.Hopper:
    """A Hopper whose model carries the suction plugin (mjcb_passive stays free)."""
    native.load_plugin()
    p = HopperParams(substrate=substrate, voltage_v=voltage_v, bed_shear_wave_speed_m_s=v_s)
    model = hbed.compile_spec(hm.build_spec(p, suction_plugin=True))
    return hopper_mj.Hopper(p, seed=seed, model=model)


def rest_modes(v_s: float, change: ContactChange | None = None, *,
               substrate: str = "poppy") -> dict[str, Any]:
    """The stopped platform at rest on the bed, no suction: MuJoCo's heave and pitch as
    one-dof oscillators (mass, stiffness, damping along a rigid motion e: e^T M e,
    -e^T M dqacc/dq e, -e^T M dqacc/dqvel e) and the two analogs'; ``change`` installed as
    mjcb_control. Pitch is the rotation about the underside's centre, so its mass is I_psi."""
    hop = hopper_mj.Hopper(HopperParams(substrate=substrate, voltage_v=5.5,
                                        bed_shear_wave_speed_m_s=v_s), seed=None)
    m, d, p = hop.model, hop.data, hop.params
    d.ctrl[:] = 0.0
    d.qvel[:] = 0.0
    mujoco.set_mjcb_control(change)
    try:  # plain mj_step, no callback installed: no suction
        mujoco.mj_step(m, d, nstep=int(round(REST_SETTLE_S / m.opt.timestep)))
        if d.ncon != 4:
            raise RuntimeError(f"the stopped platform rests on {d.ncon} corners, not 4")
        q0, v0, nv = d.qpos.copy(), d.qvel.copy(), m.nv

        def qacc(dq: np.ndarray, dv: np.ndarray) -> np.ndarray:
            d.qpos[:] = q0
            mujoco.mj_integratePos(m, d.qpos, dq, 1.0)
            d.qvel[:] = v0 + dv
            mujoco.mj_forward(m, d)
            return d.qacc.copy()

        jq, jv = np.zeros((nv, nv)), np.zeros((nv, nv))
        for i in range(nv):
            e = np.zeros(nv)
            e[i] = 1e-9  # m or rad: far inside the 30 nm rest sinkage
            jq[:, i] = (qacc(e, 0 * e) - qacc(-e, 0 * e)) / 2e-9
            e[i] = 1e-6  # m/s or rad/s
            jv[:, i] = (qacc(0 * e, e) - qacc(0 * e, -e)) / 2e-6
        qacc(0 * v0, 0 * v0)
        mass = np.zeros((nv, nv))
        mujoco.mj_fullM(m, d, mass)
        base = m.geom("base").id
        under = d.geom_xpos[base] - np.array([0.0, 0.0, m.geom_size[base][2]])
        org = d.xpos[1].copy()
    finally:
        mujoco.set_mjcb_control(None)

    def oscillator(e: np.ndarray) -> tuple[float, float, float]:
        me = mass @ e
        return float(e @ me), float(-me @ (jq @ e)), float(-me @ (jv @ e))

    heave = np.zeros(nv)
    heave[DOF_Z] = 1.0
    pitch = np.zeros(nv)  # about y through the underside's centre: the origin moves too
    pitch[0], pitch[DOF_Z], pitch[DOF_PITCH] = org[2] - under[2], -(org[0] - under[0]), 1.0
    mz, kz, cz = oscillator(heave)
    i_psi, k_mj, c_mj = oscillator(pitch)
    lys = compliance.lysmer_contact(length_m=p.platform_length_m, width_m=p.platform_width_m,
                                    mass_kg=p.mass_kg, shear_wave_speed_m_s=v_s)
    k_psi, c_psi = halfspace_rocking(shear_wave_speed_m_s=v_s, length_m=p.platform_length_m,
                                     width_m=p.platform_width_m, inertia_kg_m2=i_psi)
    return {"v_s": v_s, "i_psi": i_psi,
            "mj_heave": roots(mz, cz, kz), "lysmer_heave": roots(p.mass_kg, lys.damping_n_s_m,
                                                                 lys.stiffness_n_m),
            "mj_pitch": roots(i_psi, c_mj, k_mj), "halfspace_pitch": roots(i_psi, c_psi, k_psi),
            "mj_k_psi": k_mj, "mj_c_psi": c_mj, "k_psi": k_psi, "c_psi": c_psi}


def halfspace_scales(modes: dict[str, Any]) -> tuple[float, float]:
    """(s_k, s_b) that turn MuJoCo's rocking in full contact into the half-space's."""
    return modes["k_psi"] / modes["mj_k_psi"], modes["c_psi"] / modes["mj_c_psi"]


def run_case(substrate: str, voltage_v: float, v_s: float, change: ContactChange, *,
             duration_s: float, seed: int = 0) -> dict[str, Any]:
    """One 3D run with ``change`` installed: the gait and the census of corners in contact."""
    hop = plugin_hopper(substrate, voltage_v, v_s, seed=seed)
    m, d, p = hop.model, hop.data, hop.params
    n = int(round(duration_s / m.opt.timestep))
    omega, a = p.omega_rad_s, p.amplitude_m
    tau, gap_a, x_m, pitch = (np.empty(n) for _ in range(4))
    corners = np.empty(n, dtype=int)
    mujoco.set_mjcb_control(change)
    try:
        for i in range(n):
            mujoco.mj_step(m, d)
            gap = hop.gap_m  # the Stepper notices the step: one mj_forward for the new state
            tau[i], gap_a[i], x_m[i] = omega * d.time, gap / a, d.qpos[0]
            pitch[i], corners[i] = hop.pitch_rad, d.ncon  # ncon of that forward
    finally:
        mujoco.set_mjcb_control(None)
    late = tau > TRANSIENT_TAU
    share = np.bincount(np.minimum(corners[late], 4), minlength=5) / np.count_nonzero(late)
    return {"substrate": substrate, "voltage_v": voltage_v, "v_s": v_s,
            "full": change.full, "edge": change.edge, "share": share,
            **step_gait(tau, gap_a, x_m, pitch, corners > 0, omega)}


def _roots(pair: tuple[complex, complex]) -> str:
    return " / ".join(f"{z.real:.0f}" + (f"{z.imag:+.0f}j" if z.imag else "") for z in pair)


def _run_row(r: dict[str, Any]) -> str:
    share = " / ".join(f"{s:.3f}" for s in r["share"])
    return (f"| {r['substrate']} | {r['v_s']:g} | ({r['full'][0]:.3g}, {r['full'][1]:.3g}) | "
            f"({r['edge'][0]:g}, {r['edge'][1]:g}) | {share} | {r['speed_cm_s']:.1f} | "
            f"{r['period1_periods']} | {r['period1_max_apex_a']:.2f} | {r['period2_periods']} | "
            f"{r['hops_per_period']:.2f} | {r['tilt_deg']:.2f} | "
            f"{'yes' if o2_holds(r) else 'no'} |")


def markdown(modes: list[dict[str, Any]], checked: list[dict[str, Any]],
             census: list[dict[str, Any]], changed: list[dict[str, Any]], duration_s: float,
             command: str) -> str:
    out = [f"# The contact's distribution over the base: a trial\n\nGenerated by `{command}` "
           "(method in its docstring); the reading is in docs/validation_reading.md.\n",
           "## At rest: heave and rocking on the bed\n",
           "Roots (slow / fast, 1/s) of the stopped platform's heave and pitch on poppy seeds. "
           "MuJoCo: from its linearised dynamics; Lysmer: the heave analog the solref is set "
           "from; half-space: Hall's rocking analog. k_psi, c_psi: the pitch spring (N m/rad) "
           "and dashpot (N m s/rad), MuJoCo's from its roots and I_psi. Last column: "
           "MuJoCo's pitch roots with the full-contact change of section 3 installed.\n",
           "| V_s (m/s) | I_psi (kg m^2) | heave: MuJoCo | heave: Lysmer | pitch: MuJoCo | "
           "pitch: half-space | k_psi: MuJoCo / half-space | c_psi: MuJoCo / half-space | "
           "pitch: MuJoCo with the change |", "|---" * 9 + "|"]
    for mo, ch in zip(modes, checked, strict=True):
        out.append(f"| {mo['v_s']:g} | {mo['i_psi']:.3g} | {_roots(mo['mj_heave'])} | "
                   f"{_roots(mo['lysmer_heave'])} | {_roots(mo['mj_pitch'])} | "
                   f"{_roots(mo['halfspace_pitch'])} | {mo['mj_k_psi']:.3g} / {mo['k_psi']:.3g}"
                   f" | {mo['mj_c_psi']:.3g} / {mo['c_psi']:.3g} | {_roots(ch['mj_pitch'])} |")
    head = ("| bed | V_s (m/s) | full (s_k, s_b) | edge (s_k, s_b) | corners 0 / 1 / 2 / 3 / 4 "
            "| speed (cm/s) | one-period run (periods) | its highest hop (A) | two-period run "
            "| hops per period | tilt (deg) | O2 |")
    out += ["", "## At 5.5 V: how the bed holds the base\n",
            f"{duration_s:g} s, free joint, seed 0, the default model. Share of the recorded "
            "steps after the transient with 0, 1, 2, 3 and 4 corners in contact, then the gait "
            "and O2's criterion on the run (a one-period run of >= 10 periods within 2 A).\n",
            head, "|---" * 12 + "|"]
    out += [_run_row(r) for r in census]
    out += ["", "## At 5.5 V and the default bed: the contact changed\n",
            "full (s_k, s_b): the rocking in full contact scaled to the half-space's (the "
            "rest roots' last column); edge (s_k, s_b): K and B on one to three corners. "
            "Columns as above.\n", head, "|---" * 12 + "|"]
    out += [_run_row(r) for r in changed]
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv)
    modes = [rest_modes(v) for v in V_S_M_S]
    checked = [rest_modes(mo["v_s"], ContactChange(full=halfspace_scales(mo))) for mo in modes]
    centre = modes[1]
    plans = [("census", v, ContactChange()) for v in CENSUS_V_S_M_S]
    plans.append(("changed", centre["v_s"], ContactChange(full=halfspace_scales(centre))))
    plans += [("changed", centre["v_s"], ContactChange(edge=e)) for e in EDGE_SCALES]
    runs: dict[str, list[dict[str, Any]]] = {"census": [], "changed": []}
    for substrate in ("poppy", "millet"):
        for kind, v_s, change in plans:
            t0 = time.perf_counter()
            r = run_case(substrate, 5.5, v_s, change, duration_s=args.duration_s)
            runs[kind].append(r)
            print(f"  {substrate} V_s {v_s:g} full {change.full} edge {change.edge}: "
                  f"{r['period1_periods']} one-period, {time.perf_counter() - t0:.1f} s",
                  flush=True)
    command = "python benchmarks/contact_distribution_trial.py" + (
        f" --out {args.out}" if args.out else "")
    finish(markdown(modes, checked, runs["census"], runs["changed"], args.duration_s, command),
           args.out)


if __name__ == "__main__":
    main()
