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
4. The contact's impedance d (solimp), which the bed's derivation does not fix. MuJoCo moves a
   contact row as a1 = (1 - d) a0 + d a_ref (a0: the acceleration without the contact), so
   with a solref whose free response is Lysmer's the contact is Lysmer's spring and dashpot
   driven by (1 - d) of the applied force, the rest held rigidly (Modeling, "Solver
   parameters": the sinkage at rest is (1 - d) of the spring's). Scanned towards Lysmer's own
   forced response (d -> 0) with d = dmin = dmax, the solref keeping Lysmer's free response,
   and impratio raised by (1 - d) / d against the default's, so that the friction rows are
   regularised as they are at d = 0.9. On the base's four corner rows the
   heave's effective impedance is not d (the rows share the body's inverse inertia), so the
   solref is set from the heave measured at rest (:func:`set_impedance`), and the share of a
   sustained load that reaches the spring is measured, not assumed. At d = 0.1 the stopped
   base no longer comes to rest on four corners, so the scan stops at 0.2.
Free joint, seed 0, the plane bed, the suction by the engine plugin "hopper.suction". The
gait is measured as the air-inertia trial does (events from the contact's presence).
"""

from __future__ import annotations

import functools
import math
import time
from typing import Any

import mujoco
import numpy as np
from trial_common import SOFT_CONTACT, command_line, finish, parse_args, step_gait

import hopper_mj
from hopper_mj.engine.trajectory import TRANSIENT_TAU
from hopper_mj.experiments.observe import o2_holds
from hopper_mj.physics import bed as hbed
from hopper_mj.physics import compliance, native
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

REST_SETTLE_S = 0.8  # the stopped platform settles (slowest root: 220 1/s at the soft end)
DOF_Z, DOF_PITCH = 2, 4  # the free joint's world z and body-frame y rate
V_S_M_S = (compliance.SHEAR_WAVE_SPEED_RANGE_M_S[0], compliance.SHEAR_WAVE_SPEED_M_S,
           compliance.SHEAR_WAVE_SPEED_RANGE_M_S[1])  # the rest modes: ends and centre
CENSUS_V_S_M_S = (3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, compliance.SHEAR_WAVE_SPEED_M_S,
                  compliance.SHEAR_WAVE_SPEED_RANGE_M_S[1])
"""The census's V_s, as it ran (a record of the soft-contact model, trial_common): its own,
not the model's V_s scan (gait_scans), which has moved since."""
"""The census: the V_s scan of docs/validation.md, and the stiff end."""
IMPEDANCES = (0.9, 0.5, 0.2)  # d = dmin = dmax; at 0.1 the stopped base does not rest on 4
IMPEDANCE_V_S_M_S = (compliance.SHEAR_WAVE_SPEED_RANGE_M_S[0], compliance.SHEAR_WAVE_SPEED_M_S)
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


def normal_rows(d: mujoco.MjData) -> np.ndarray:
    """The efc rows of the contacts' normal directions (each contact's first row)."""
    return np.array([d.contact[i].efc_address for i in range(d.ncon)], dtype=int)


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
        self.label = ("none" if full == edge == (1.0, 1.0) else
                      f"full contact: rocking s_k {full[0]:.3g}, s_b {full[1]:.3g}"
                      if edge == (1.0, 1.0) else
                      f"edges: K x {edge[0]:g}, B x {edge[1]:g}")

    def __call__(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        n = d.ncon
        if n == 0 or (n == 4 and self.full == (1.0, 1.0)) or (n < 4 and self.edge == (1.0, 1.0)):
            return
        rows = normal_rows(d)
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


def plugin_hopper(substrate: str, voltage_v: float, v_s: float, seed: int | None = 0, *,
                  impedance: float | None = None) -> hopper_mj.Hopper:
    """A Hopper whose model carries the suction plugin (mjcb_passive stays free), its bed
    contact at ``impedance`` (:func:`set_impedance`; None: the default model's)."""
    native.load_plugin()
    p = HopperParams(substrate=substrate, voltage_v=voltage_v, bed_shear_wave_speed_m_s=v_s,
                     **SOFT_CONTACT)
    model = hbed.compile_spec(hm.build_spec(p, suction_plugin=True))
    if impedance is not None:
        set_impedance(model, p, impedance)
    return hopper_mj.Hopper(p, seed=seed, model=model)


def settle(hop: hopper_mj.Hopper) -> None:
    """REST_SETTLE_S of plain mj_step (no callback installed: no suction), then one forward;
    raises unless the base then rests on its four corners."""
    m, d = hop.model, hop.data
    mujoco.mj_step(m, d, nstep=int(round(REST_SETTLE_S / m.opt.timestep)))
    mujoco.mj_forward(m, d)
    if d.ncon != 4:
        raise RuntimeError(f"the stopped platform rests on {d.ncon} corners, not 4")


def stopped_hopper(v_s: float, impedance: float | None, substrate: str = "poppy"
                   ) -> hopper_mj.Hopper:
    """The default hopper (no suction plugin) at V_s, its bed contact at ``impedance``
    (:func:`set_impedance`; None: the default model's), started from rest, rotor stopped."""
    p = HopperParams(substrate=substrate, voltage_v=5.5, bed_shear_wave_speed_m_s=v_s,
                     **SOFT_CONTACT)
    hop = hopper_mj.Hopper(p, seed=None)
    if impedance is not None:
        set_impedance(hop.model, p, impedance)
        hop.reset(None)
    hop.data.ctrl[:] = 0.0
    hop.data.qvel[:] = 0.0
    return hop


def _rest_oscillators(hop: hopper_mj.Hopper, change: ContactChange | None = None
                      ) -> dict[str, tuple[float, float, float]]:
    """The stopped platform of ``hop`` at rest on the bed, no suction: its heave and its pitch
    about the underside's centre as one-dof oscillators (mass, stiffness, damping) along the
    rigid motion e: e^T M e, -e^T M dqacc/dq e, -e^T M dqacc/dqvel e; ``change`` installed as
    mjcb_control."""
    m, d = hop.model, hop.data
    d.ctrl[:] = 0.0
    d.qvel[:] = 0.0
    mujoco.set_mjcb_control(change)
    try:
        settle(hop)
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
    return {"heave": oscillator(heave), "pitch": oscillator(pitch)}


def _lysmer(p: HopperParams) -> compliance.BedContact:
    return compliance.lysmer_contact(length_m=p.platform_length_m, width_m=p.platform_width_m,
                                     mass_kg=p.mass_kg,
                                     shear_wave_speed_m_s=p.bed_shear_wave_speed_m_s)


def _impedance_settings(model: mujoco.MjModel, impedance: float,
                        solref: tuple[float, float]) -> None:
    """solimp d = dmin = dmax and ``solref`` on the bed contact's two geoms, impratio raised
    by (1 - d) / d over the default's (1 - d0) / d0."""
    for g in (model.geom("base").id, model.geom("bed").id):
        model.geom_solimp[g][:2] = impedance
        model.geom_solref[g] = solref
    d0 = compliance.MUJOCO_IMPEDANCE
    model.opt.impratio *= ((1.0 - impedance) / impedance) / ((1.0 - d0) / d0)


@functools.cache
def _calibrated_solref(p: HopperParams, impedance: float) -> tuple[float, float]:
    """The solref that gives the base at ``impedance`` Lysmer's free heave, found from the
    heave measured at rest on a model without the suction (once per params and d)."""
    lys = _lysmer(p)
    first = (2.0 * p.mass_kg / lys.damping_n_s_m, lys.dampratio)
    calibration = hm.build_model(p)  # no plugin: the suction's damping stays out
    _impedance_settings(calibration, impedance, first)
    _, k, c = _rest_oscillators(hopper_mj.Hopper(p, seed=None, model=calibration))["heave"]
    tc = first[0] * c / lys.damping_n_s_m
    return tc, first[1] * math.sqrt(k / lys.stiffness_n_m) * first[0] / tc


def set_impedance(m: mujoco.MjModel, p: HopperParams, impedance: float) -> None:
    """The bed contact of ``m`` at impedance d = dmin = dmax, its solref chosen so that the
    base's free heave at rest is Lysmer's spring and dashpot, and the friction rows
    regularised as at the default (impratio x (1 - d) / d over (1 - d0) / d0, d0 =
    compliance.MUJOCO_IMPEDANCE). On four corner rows the heave's effective impedance is not
    d, so the solref is found from the measured heave: its damping goes as 1 / timeconst,
    its stiffness as 1 / (timeconst dampratio)^2."""
    if not 0.0 < impedance < 1.0:
        raise ValueError(f"impedance={impedance!r}: give a value in (0, 1)")
    _impedance_settings(m, impedance, _calibrated_solref(p, impedance))


def rest_modes(v_s: float, change: ContactChange | None = None, *,
               substrate: str = "poppy", impedance: float | None = None) -> dict[str, Any]:
    """MuJoCo's heave and pitch roots at rest (:func:`_rest_oscillators`) and the two
    analogs' (1/s), with the springs and dashpots of pitch; the bed contact at
    ``impedance`` (:func:`set_impedance`; None: the default model's)."""
    hop = stopped_hopper(v_s, impedance, substrate)
    p = hop.params
    osc = _rest_oscillators(hop, change)
    mz, kz, cz = osc["heave"]
    i_psi, k_mj, c_mj = osc["pitch"]
    lys = _lysmer(p)
    k_psi, c_psi = halfspace_rocking(shear_wave_speed_m_s=v_s, length_m=p.platform_length_m,
                                     width_m=p.platform_width_m, inertia_kg_m2=i_psi)
    return {"v_s": v_s, "i_psi": i_psi,
            "mj_heave": roots(mz, cz, kz), "lysmer_heave": roots(p.mass_kg, lys.damping_n_s_m,
                                                                 lys.stiffness_n_m),
            "mj_pitch": roots(i_psi, c_mj, k_mj), "halfspace_pitch": roots(i_psi, c_psi, k_psi),
            "mj_k_psi": k_mj, "mj_c_psi": c_mj, "k_psi": k_psi, "c_psi": c_psi}


def load_sinkage_ratio(v_s: float, impedance: float | None, *, load_n: float = 0.05,
                       substrate: str = "poppy") -> float:
    """The stopped platform's extra sinkage under an added downward load at its centre of
    mass (mean over the four corner rows), over Lysmer's F / k: 1 - d in MuJoCo's contact."""
    hop = stopped_hopper(v_s, impedance, substrate)
    d = hop.data
    sinkage = []
    for load in (0.0, load_n):
        d.xfrc_applied[1, 2] = -load
        settle(hop)
        rows = normal_rows(d)
        sinkage.append(float(np.mean(d.efc_margin[rows] - d.efc_pos[rows])))
    return (sinkage[1] - sinkage[0]) / (load_n / _lysmer(hop.params).stiffness_n_m)


def halfspace_scales(modes: dict[str, Any]) -> tuple[float, float]:
    """(s_k, s_b) that turn MuJoCo's rocking in full contact into the half-space's."""
    return modes["k_psi"] / modes["mj_k_psi"], modes["c_psi"] / modes["mj_c_psi"]


def run_case(substrate: str, voltage_v: float, v_s: float,
             change: ContactChange, *, duration_s: float, seed: int = 0,
             impedance: float | None = None) -> dict[str, Any]:
    """One 3D run with ``change`` installed (and the bed contact at ``impedance``): the gait
    and the census of corners in contact."""
    hop = plugin_hopper(substrate, voltage_v, v_s, seed=seed, impedance=impedance)
    m, d, p = hop.model, hop.data, hop.params
    n = int(round(duration_s / m.opt.timestep))
    omega, a = p.omega_rad_s, p.amplitude_m
    tau, gap_a, x_m, pitch = (np.empty(n) for _ in range(4))
    corners = np.empty(n, dtype=int)
    mujoco.set_mjcb_control(change)
    try:
        with hop.suction():  # the plugin applies the suction: the callback stands down
            for i in range(n):
                hop.step()  # raises SimulationDiverged, naming the time, if it goes unstable
                gap = hop.gap_m  # one mj_forward for the new state
                tau[i], gap_a[i], x_m[i] = omega * d.time, gap / a, d.qpos[0]
                pitch[i], corners[i] = hop.pitch_rad, d.ncon  # ncon of that forward
    finally:
        mujoco.set_mjcb_control(None)
    label = change.label if impedance is None else f"impedance d {impedance:g}"
    late = tau > TRANSIENT_TAU
    share = np.bincount(np.minimum(corners[late], 4), minlength=5) / np.count_nonzero(late)
    return {"substrate": substrate, "voltage_v": voltage_v, "v_s": v_s,
            "change": label, "share": share,
            **step_gait(tau, gap_a, x_m, pitch, corners > 0, omega)}


def _roots(pair: tuple[complex, complex]) -> str:
    return " / ".join(f"{z.real:.0f}" + (f"{z.imag:+.0f}j" if z.imag else "") for z in pair)


def _run_row(r: dict[str, Any]) -> str:
    share = " / ".join(f"{s:.3f}" for s in r["share"])
    return (f"| {r['substrate']} | {r['v_s']:g} | {r['change']} | {share} | "
            f"{r['speed_cm_s']:.1f} | {r['period1_periods']} | {r['period1_max_apex_a']:.2f} | "
            f"{r['period2_periods']} | {r['hops_per_period']:.2f} | {r['tilt_deg']:.2f} | "
            f"{'yes' if o2_holds(r) else 'no'} ({r['period1_within_periods']}) |")


def markdown(modes: list[dict[str, Any]], checked: list[dict[str, Any]],
             census: list[dict[str, Any]], changed: list[dict[str, Any]],
             impedance_rest: list[dict[str, Any]], impedance_runs: list[dict[str, Any]],
             duration_s: float, command: str) -> str:
    out = [f"# The bed's contact over the base: a trial\n\nGenerated by `{command}` "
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
    head = ("| bed | V_s (m/s) | change | corners 0 / 1 / 2 / 3 / 4 | speed (cm/s) | "
            "one-period run (periods) | its highest hop (A) | two-period run | hops per period "
            "| tilt (deg) | O2 |")
    out += ["", "## At 5.5 V: how the bed holds the base\n",
            f"{duration_s:g} s, free joint, seed 0, the default model. Share of the recorded "
            "steps after the transient with 0, 1, 2, 3 and 4 corners in contact, then the gait "
            "and O2's criterion on the run (a one-period run of >= 10 periods with every hop "
            "within 2 A; in brackets that run's length).\n",
            head, "|---" * 11 + "|"]
    out += [_run_row(r) for r in census]
    out += ["", "## At 5.5 V and the default bed: the contact changed\n",
            "Full contact: the rocking scaled to the half-space's (the rest roots' last "
            "column); edges: K and B scaled on one to three corners. Columns as above.\n",
            head, "|---" * 11 + "|"]
    out += [_run_row(r) for r in changed]
    out += ["", "## The contact's impedance d\n",
            "At rest on poppy seeds at the default bed: MuJoCo's heave roots (slow / fast, "
            "1/s; Lysmer's: " + _roots(modes[1]["lysmer_heave"]) + ") and the extra sinkage "
            "under an added 0.05 N at the centre of mass over Lysmer's F / k: the share of a "
            "sustained load that reaches the spring. 0.9 (default) is the default model "
            "(dmin 0.9, dmax 0.95, the solref of compliance.py); the others have d = dmin = "
            "dmax and the solref of set_impedance.\n",
            "| impedance d | heave: MuJoCo | sinkage / (F / k) | 1 - d |", "|---" * 4 + "|"]
    for r in impedance_rest:
        label = "0.9 (default)" if r["impedance"] is None else f"{r['impedance']:g}"
        one_minus = 1.0 - (compliance.MUJOCO_IMPEDANCE if r["impedance"] is None
                           else r["impedance"])
        out.append(f"| {label} | {_roots(r['mj_heave'])} | {r['sinkage_ratio']:.3f} | "
                   f"{one_minus:.3g} |")
    out += ["", "At 5.5 V, the bed at the soft end and the centre. Columns as above.\n", head,
            "|---" * 11 + "|"]
    out += [_run_row(r) for r in impedance_runs]
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv)
    modes = [rest_modes(v) for v in V_S_M_S]
    checked = [rest_modes(mo["v_s"], ContactChange(full=halfspace_scales(mo))) for mo in modes]
    centre = modes[1]
    plans: list[tuple[str, float, ContactChange, float | None]] = [
        ("census", v, ContactChange(), None) for v in CENSUS_V_S_M_S]
    plans.append(("changed", centre["v_s"], ContactChange(full=halfspace_scales(centre)), None))
    plans += [("changed", centre["v_s"], ContactChange(edge=e), None) for e in EDGE_SCALES]
    plans += [("impedance", v, ContactChange(), imp)
              for v in IMPEDANCE_V_S_M_S for imp in IMPEDANCES]
    runs: dict[str, list[dict[str, Any]]] = {"census": [], "changed": [], "impedance": []}
    for substrate in ("poppy", "millet"):
        for kind, v_s, change, imp in plans:
            t0 = time.perf_counter()
            r = run_case(substrate, 5.5, v_s, change, duration_s=args.duration_s,
                         impedance=imp)
            runs[kind].append(r)
            print(f"  {substrate} V_s {v_s:g}, {r['change']}: {r['period1_periods']} "
                  f"one-period, {time.perf_counter() - t0:.1f} s", flush=True)
    impedance_rest = [{"impedance": imp, "mj_heave": rest_modes(centre["v_s"],
                                                                impedance=imp)["mj_heave"],
                       "sinkage_ratio": load_sinkage_ratio(centre["v_s"], imp)}
                      for imp in (None, *IMPEDANCES)]
    command = command_line("contact_distribution_trial", args.out)
    finish(markdown(modes, checked, runs["census"], runs["changed"], impedance_rest,
                    runs["impedance"], args.duration_s, command), args.out)


if __name__ == "__main__":
    main()
