"""The suction as a pressure field under the base (issue 12: a trial, not the model)

    .venv/bin/python benchmarks/pressure_field_trial.py [--duration-s 2] [--out FILE.md]

The model's suction is local: patch k of the base feels p_k = v_k / (1 + s_k) (in units of
M omega alpha_z per area weight, v_k its speed into the bed, s_k = (g_k / h)^3 at its gap
g_k), i.e. the bed's path (conductance 1) and the squeeze film's (s_k) in parallel, patch by
patch. tilt_film_trial.py and bed_share_trial.py scale the rotation's part of that law by
one share per path. Here the two paths are the fields they stand for, on the suction's own
8 x 8 patches, for any motion of the base and any gaps:

    (C_bed + C_film(g)) p = v.

- C_bed, the bed's path: the inverse of the patches' resistance matrix R (R_kj: the mean
  pressure on patch k when patch j alone draws unit inflow through the surface, p = 0 on
  the open surface around the base), from bed_share_trial.BaseGrid (Darcy flow in the
  half-space, with the pore gas's compressibility at omega L^2 / D; 4 x 4 fine cells a
  patch), normalised by the static heave: C_bed = r_0 R^-1 with r_0 the mean of R(0) 1, so
  a uniform v at contact gives the law's heave exactly (static) or Re F(omega) / F(0) of
  it (compressible: R = Re R(omega), the dissipative part at the motor's frequency; the gas's
  elastic part is left out, as in bed_share_trial.py).
- C_film(g), the film's path: the Reynolds equation's flux balance on the patches,
  -div(g^3 grad p) with p = 0 beyond the base's edges (faces between neighbours carry the
  mean of their g^3, edge faces half a cell to p = 0), normalised so that a uniform gap g
  gives the law's (h / g)^3 in heave.
With C_bed = 1 and C_film = diag(s) the field is the local law (tested to rounding). The
trial adds the difference between the field's patch forces and the law's as qfrc_applied,
evaluated at each step's start and held through its RK4 stages (tilt_film_trial.run_case's
``extra``). Level plane beds, alpha_x = 0 (the model's): the suction is normal to the bed.

The header prints each field's tilt share on the patches (the torque for a unit pitch rate at
contact against the local law's) beside bed_share_trial.py's continuum shares. Three
variants, on the two 5.5 V gallops and cornmeal at 3 V, seeds 0-2: both paths as fields
with the incompressible bed; both with the compressible bed; and the compressible bed's field
with the law's local film.

With --checks the incompressible fields run on poppy seeds at 5.5 V, seeds 0-2, where the
model's flatness was in question: on 16 x 16 patches (the discretisation), on the stiffest
beds of docs/stability.md (issue 12's target: flat at every bed stiffness down to the 2.5e-5
s contact), and with O9's motor placements (benchmarks/bed_share_trial.PLACEMENTS).

With --coupling the trial prints, without running the model, how the local law and the fields
(incompressible bed) act on a base tilted in flight (tilted_response): the heave's force and
its torque for a unit heave speed, and the tilt's torque for a unit tilt speed, at a centre
gap g_0 and tilt angle theta (the patches' gaps g_0 + theta x / A).
"""

from __future__ import annotations

import time
from typing import Any

import mujoco
import numpy as np
import stability_table
import tilt_film_trial
from bed_share_trial import PLACEMENTS, BaseGrid, bed_omega_l2_over_d
from trial_common import LOCAL_LAW, command_line, finish, parse_args, per_seed_cells, run_parallel

import hopper_mj
from hopper_mj.physics import aero
from hopper_mj.physics.params import HopperParams
from hopper_mj.physics.pressure_field import assemble_film, film_faces
from hopper_mj.physics.surface import height_above_bed_m

PATCHES = 8  # the model's suction patches a side (aero_patches)
FINE = 4  # fine cells a patch side in the bed's solve: 32 across the base
CASES = (("poppy", 5.5), ("millet", 5.5), ("cornmeal", 3.0))
SEEDS = (0, 1, 2)
VARIANTS = (  # (label, bed's compressibility, film as a field)
    ("fields, incompressible bed", False, True),
    ("fields, compressible bed", True, True),
    ("compressible bed's field, local film", True, False))


def bed_resistance(omega_l2_over_d: float, n: int = PATCHES, fine: int = FINE) -> np.ndarray:
    """R (n^2, n^2), complex: the mean pressure on each patch for unit inflow through each
    patch alone (mu / kappa = 1, lengths in L; patch k = i n + j, i along x, as
    hopper_mj.physics.aero.patch_grid orders them)."""
    grid = BaseGrid("square", omega_l2_over_d, cells=n * fine)
    i = np.minimum(((grid.x + 0.5) * n).astype(int), n - 1)
    j = np.minimum(((grid.y + 0.5) * n).astype(int), n - 1)
    patch = i * n + j
    counts = np.bincount(patch, minlength=n * n)
    out = np.empty((n * n, n * n), dtype=complex)
    for k in range(n * n):
        p = grid.solve((patch == k).astype(float))
        out[:, k] = (np.bincount(patch, weights=p.real, minlength=n * n)
                     + 1j * np.bincount(patch, weights=p.imag, minlength=n * n)) / counts
    return out


def film_operator(cubes: np.ndarray, faces: tuple[np.ndarray, np.ndarray, np.ndarray]
                  ) -> np.ndarray:
    """-div(g^3 grad p) on the patches (unnormalised) for the patches' g^3 ``cubes``, a face
    carrying the mean of its two patches' g^3: this trial's rule (the model's,
    hopper_mj.physics.pressure_field.film_operator, conducts as the linear channel)."""
    a, b, _ = faces
    return assemble_film(0.5 * (cubes[a] + cubes[b]), cubes, faces)


class PressureField:
    """The field suction on a law's patches (the module docstring): ``bed`` the patches'
    resistance matrix (None: the local law's, 1), ``field_film`` the Reynolds film (else
    the law's local s_k)."""

    def __init__(self, law: aero.AeroLaw, bed: np.ndarray | None, *, field_film: bool,
                 static_bed: np.ndarray | None = None):
        n2 = law.patch_weight.size
        if law.alpha_x != 0.0 or law.cutoff != "cubic" or law.bed.kind != "plane":
            raise ValueError(f"PressureField: needs alpha_x 0, the cubic cutoff and a level "
                             f"plane bed (got alpha_x {law.alpha_x}, cutoff {law.cutoff!r}, "
                             f"bed {law.bed.kind!r})")
        if bed is None:
            self.c_bed = np.eye(n2)
        else:
            ref = bed if static_bed is None else static_bed
            self.c_bed = float(ref.real.sum(axis=1).mean()) * np.linalg.inv(bed.real)
        self.faces = film_faces(int(round(np.sqrt(n2)))) if field_film else None
        if self.faces is not None:  # r_1: the unit film's heave resistance
            self.r1 = float(np.linalg.solve(film_operator(np.ones(n2), self.faces),
                                            np.ones(n2)).mean())
        self.law = law

    def pressures(self, gap_a: np.ndarray, vz: np.ndarray) -> np.ndarray:
        """p (units of v; the law's is v / (1 + s)) on the patches at gaps ``gap_a`` (A)
        moving at ``vz`` (upward positive, the law's v_n on a level bed)."""
        s = (np.maximum(gap_a, 0.0) / self.law.h) ** 3
        film = (np.diag(s) if self.faces is None
                else self.r1 * film_operator(s, self.faces))
        return np.linalg.solve(self.c_bed + film, vz)

    def patch_forces_z(self, xpos: np.ndarray, xmat: np.ndarray, lin_vel: np.ndarray,
                       ang_vel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lever arms (3, n) and the field's vertical patch forces (n,), world frame."""
        law = self.law
        r = xmat @ law.patch_pos_m.T
        vz = lin_vel[2] + ang_vel[0] * r[1] - ang_vel[1] * r[0]
        gap_a = height_above_bed_m(law.bed, (r + xpos[:, None]).T) / law.amplitude_m
        p = self.pressures(gap_a, vz)
        return r, -law.alpha_z * law.mass_kg * law.omega_rad_s * law.patch_weight * p

    def apply(self, law: aero.AeroLaw, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """Add the field's patch forces minus the law's to qfrc_applied (``law`` is the
        model's, the one this field was built on)."""
        body = law.body_id
        vel6 = np.empty(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body, vel6, 0)
        xpos, xmat = d.xpos[body], d.xmat[body].reshape(3, 3)
        r, local = law.patch_forces(xpos, xmat, vel6[3:], vel6[:3])
        _, fz = self.patch_forces_z(xpos, xmat, vel6[3:], vel6[:3])
        f = -local
        f[2] += fz
        mujoco.mj_applyFT(m, d, f.sum(axis=1), np.cross(r.T, f.T).sum(axis=0), xpos, body,
                          d.qfrc_applied)


def tilt_share(field: PressureField) -> float:
    """The field's pitch damping at contact over the local law's: the torque sum_k w_k x_k
    p_k for v_k = x_k (unit pitch rate, all gaps 0) against sum_k w_k x_k^2."""
    x = field.law.patch_pos_m[:, 0]
    w = field.law.patch_weight
    p = field.pressures(np.zeros(x.size), x)
    return float((w * x * p).sum() / (w * x * x).sum())


def tilted_response(field: PressureField, gap0_a: float, tilt_rad: float
                    ) -> tuple[float, float, float]:
    """(heave, heave's torque, tilt's torque) on a base at centre gap ``gap0_a`` (A) tilted
    by ``tilt_rad`` about y: sum w p for v = 1; sum w x p / l for v = 1; sum w x p / l for
    v = x / l, with l = sqrt(sum w x^2) (so the local law at zero tilt gives c, 0, c)."""
    x = field.law.patch_pos_m[:, 0]
    w = field.law.patch_weight
    lever = float(np.sqrt((w * x * x).sum()))
    gap = gap0_a + tilt_rad * x / field.law.amplitude_m
    p_heave = field.pressures(gap, np.ones(x.size))
    p_tilt = field.pressures(gap, x / lever)
    return (float((w * p_heave).sum()), float((w * x * p_heave).sum() / lever),
            float((w * x * p_tilt).sum() / lever))


COUPLING_GAPS_A = (0.2, 0.5, 1.0)
COUPLING_TILTS_DEG = (0.25, 0.5, 1.0)


def coupling_markdown(law: aero.AeroLaw, static: np.ndarray, command: str) -> str:
    local = PressureField(law, None, field_film=False)
    field = PressureField(law, static, field_film=True)
    out = ["# The suction on a base tilted in flight: the local law and the fields\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"Poppy seeds at 5.5 V (h = {law.h:.3f} A, A = {1e3 * law.amplitude_m:.3g} mm), "
           f"{PATCHES} x {PATCHES} patches, the incompressible bed. Per unit speed, in the "
           "law's units (its heave at contact is 1): the heave's force, the heave's torque "
           "(about the base's centre, over the lever sqrt(sum w x^2)) and the tilt's torque. "
           "The gaps are g_0 + theta x / A.\n",
           "| g_0 (A) | theta (deg) | heave: law / field | heave's torque: law / field | "
           "tilt's torque: law / field | field / law: heave's torque, tilt's torque |",
           "|---" * 6 + "|"]
    for g0 in COUPLING_GAPS_A:
        for deg in COUPLING_TILTS_DEG:
            a = tilted_response(local, g0, np.radians(deg))
            b = tilted_response(field, g0, np.radians(deg))
            out.append(f"| {g0:g} | {deg:g} | {a[0]:.3f} / {b[0]:.3f} | {a[1]:.4f} / "
                       f"{b[1]:.4f} | {a[2]:.3f} / {b[2]:.3f} | {b[1] / a[1]:.2f}, "
                       f"{b[2] / a[2]:.2f} |")
    return "\n".join(out) + "\n"


def film_tilt_share(field: PressureField, gap_a: float = 3.0) -> float:
    """The film field's tilt share far above the cutoff (all gaps ``gap_a`` A, where the
    film's conductance dwarfs the bed's)."""
    x = field.law.patch_pos_m[:, 0]
    w = field.law.patch_weight
    gaps = np.full(x.size, gap_a)
    p, p_heave = field.pressures(gaps, x), field.pressures(gaps, np.ones(x.size))
    return float((w * x * p).sum() / ((w * p_heave).sum() * (w * x * x).sum()))


def run(case: tuple[str, float, str, np.ndarray, np.ndarray, bool, int, float]
        ) -> dict[str, Any]:
    """One run: (substrate, voltage, label, bed's R, static R, film as a field, seed,
    duration)."""
    substrate, voltage_v, label, bed, static, field_film, seed, duration_s = case
    return checked_run((substrate, voltage_v, {}, label, bed, static, field_film, seed,
                        duration_s))


def checked_run(case: tuple[str, float, dict[str, Any], str, np.ndarray, np.ndarray, bool,
                            int, float]) -> dict[str, Any]:
    """As :func:`run`, with the design's ``overrides`` after the voltage; the resistance
    matrices are on the overrides' patches."""
    substrate, voltage_v, overrides, label, bed, static, field_film, seed, duration_s = case
    fields: dict[int, PressureField] = {}

    def extra(law: aero.AeroLaw, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        if id(law) not in fields:
            fields[id(law)] = PressureField(law, bed, field_film=field_film, static_bed=static)
        fields[id(law)].apply(law, m, d)

    r = tilt_film_trial.run_case(substrate, voltage_v, overrides, 1.0, duration_s=duration_s,
                                 seed=seed, extra=extra)
    return {"substrate": substrate, "voltage_v": voltage_v, "variant": label, "seed": seed,
            "overrides": overrides, **r}


def check_cases(duration_s: float) -> list[tuple[Any, ...]]:
    """--checks: (label, case) per run; the incompressible fields on poppy seeds at 5.5 V."""
    static = {n: bed_resistance(0.0, n=n) for n in (PATCHES, 2 * PATCHES)}
    base = HopperParams(substrate="poppy", voltage_v=5.5)
    stiff = [v for v in stability_table.shear_wave_speeds_m_s(base)
             if v > base.bed_shear_wave_speed_m_s]
    designs: list[tuple[str, dict[str, Any]]] = [
        (f"{2 * PATCHES} x {2 * PATCHES} patches", {"aero_patches": 2 * PATCHES})]
    designs += [(f"V_s {v:g} m/s", {"bed_shear_wave_speed_m_s": v}) for v in stiff]
    designs += [(f"motor {label}", overrides) for label, overrides in PLACEMENTS[1:]]
    out = []
    for label, overrides in designs:
        n = overrides.get("aero_patches", PATCHES)
        out += [(label, ("poppy", 5.5, overrides, VARIANTS[0][0], static[n], static[n], True,
                         seed, duration_s)) for seed in SEEDS]
    return out


def checks_markdown(labels: list[str], rows: list[dict[str, Any]], duration_s: float,
                    command: str) -> str:
    out = ["# The pressure field's checks: a trial\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"Poppy seeds at 5.5 V, both paths as fields with the incompressible bed (the "
           f"first row of docs/pressure_field.md is the same on {PATCHES} x {PATCHES} patches, "
           f"the default bed and the centred motor), {duration_s:g} s, free joint, seeds "
           + ", ".join(map(str, SEEDS)) + " (per seed, separated by /). Timestep: the model's "
           "for each design.\n",
           "| design | speed (cm/s) | one-period run (periods) | its highest hop (A) | "
           "two-period run | hops per period | tilt (deg) |", "|---" * 7 + "|"]
    for label in dict.fromkeys(labels):
        runs = [r for lab, r in zip(labels, rows, strict=True) if lab == label]
        out.append(f"| {label} | {per_seed_cells(runs)} |")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv, {"--checks": "the fields on 16 x 16 patches, the "
                                      "stiffest beds and O9's placements (the docstring)",
                                      "--coupling": "the law's and the fields' forces on a "
                                      "tilted base, no runs (the docstring)"})
    if args.coupling:
        law = aero.law_of(hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5,
                                                        **LOCAL_LAW)).model)
        assert law is not None
        finish(coupling_markdown(law, bed_resistance(0.0), command_line(
            "pressure_field_trial", args.out, "--coupling")), args.out)
        return
    if args.checks:
        labelled = check_cases(args.duration_s)
        rows = run_parallel(checked_run, [case for _, case in labelled])
        finish(checks_markdown([label for label, _ in labelled], rows, args.duration_s,
                               command_line("pressure_field_trial", args.out, "--checks")),
               args.out)
        return
    t0 = time.perf_counter()
    static = bed_resistance(0.0)
    beds = {(sub, volts): bed_resistance(bed_omega_l2_over_d(sub, volts)) for sub, volts in CASES}
    print(f"  resistance matrices: {time.perf_counter() - t0:.0f} s", flush=True)
    law = aero.law_of(hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5,
                                                    **LOCAL_LAW)).model)
    assert law is not None
    shares = {"incompressible bed": tilt_share(PressureField(law, static, field_film=False)),
              "film (gaps 3 A)": film_tilt_share(PressureField(law, None, field_film=True))}
    for (sub, volts), bed in beds.items():
        field = PressureField(law, bed, field_film=False, static_bed=static)
        heave = field.pressures(np.zeros(PATCHES**2), np.ones(PATCHES**2)).mean()
        shares[f"compressible bed, {sub} {volts:g} V (heave x {heave:.3f})"] = (
            tilt_share(field) / heave)
    cases = [(sub, volts, label, beds[sub, volts] if compressible else static, static,
              field_film, seed, args.duration_s)
             for sub, volts in CASES for label, compressible, field_film in VARIANTS
             for seed in SEEDS]
    rows = run_parallel(run, cases)
    finish(markdown(rows, shares, args.duration_s, command_line("pressure_field_trial",
                                                                args.out)), args.out)


def markdown(rows: list[dict[str, Any]], shares: dict[str, float], duration_s: float,
             command: str) -> str:
    out = ["# The suction as a pressure field under the base: a trial\n",
           f"Generated by `{command}` (method in its docstring); the reading is in "
           "docs/validation_reading.md.\n",
           f"The fields' tilt shares on the model's {PATCHES} x {PATCHES} patches (against "
           "the heave of the same field): "
           + "; ".join(f"{k}: {v:.3f}" for k, v in shares.items())
           + " (continuum: the bed's 8/15 = 0.533, the square film's 0.330; the "
           "compressible bed's against the heave at omega, docs/bed_share.md).\n",
           f"{duration_s:g} s, free joint, the default bed, seeds "
           + ", ".join(map(str, SEEDS)) + " (per seed, separated by /). The local law (the "
           "model) on the same runs: docs/tilt_film.md, beta 1.\n",
           "| case | variant | speed (cm/s) | one-period run (periods) | its highest hop (A) "
           "| two-period run | hops per period | tilt (deg) |", "|---" * 8 + "|"]
    for sub, volts in CASES:
        for label, _, _ in VARIANTS:
            runs = [r for r in rows if r["substrate"] == sub and r["voltage_v"] == volts
                    and r["variant"] == label]
            out.append(f"| {sub} {volts:g} V | {label} | {per_seed_cells(runs)} |")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    main()
