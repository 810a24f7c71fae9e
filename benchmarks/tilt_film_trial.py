"""Does the suction's patch-wise locality over-damp the platform's tilt? (issue 12: a trial)

    .venv/bin/python benchmarks/tilt_film_trial.py [--duration-s 2] [--out FILE.md]

The model applies Eq. (z3) patch by patch: each patch of the base feels the whole base's
suction per unit area times its own vertical speed. That is exact for heave (the patches
sum to the 2D model's force) but not for tilt, where the air under the descending half
flows to the rising half, a shorter path than to the edges or down through the bed:

- in the squeeze film (the law's z^-3 tail, gaps above h), the Reynolds equation
  del^2 p = 12 mu z'(x, y) / z^3 with p = 0 at the edges gives a square plate's tilt torque
  T = 12 kappa_t mu L^6 theta' / z^3 (kappa_t the unit square's integral -int x psi,
  del^2 psi = x; computed below), against the local law's (12 kappa_z / 12) mu L^6 theta' / z^3
  (its heave coefficient 12 kappa_z = 0.4217, Griffin, Richardson & Yamanami 1966, times the
  base's second moment L^4 / 12): the film's tilt damping is beta_film = 12 kappa_t /
  kappa_z of the law's;
- through the bed (Darcy flow in a half-space, gaps below h; the paper's Sec. 3.1 with p = 0
  on the open surface around the base): the surface's inflow speed is (kappa / mu) times
  the half-Laplacian (-Delta)^(1/2) of the pressure under the base, so on a disc of radius
  R (Dyda, Fract. Calc. Appl. Anal. 15, 536 (2012): (-Delta)^(1/2) [(1 - r^2)^(1/2) P] =
  2 Gamma(3/2) Gamma(3/2 + l) / Gamma(1 + l) P for P harmonic of degree l) heave gives
  p = (2 / pi) (mu / kappa) v (R^2 - r^2)^(1/2), F = (4/3) (mu / kappa) R^3 v (the paper's
  estimate has ~1.2), and tilt p = (4 / (3 pi)) (mu / kappa) theta' x (R^2 - r^2)^(1/2),
  T = (8/45) (mu / kappa) R^5 theta', against the local law's F / (pi R^2) int x^2 dA =
  (1/3) (mu / kappa) R^5 theta': beta_bed = 8/15. (The same disc's film gives 1/3, the
  square's 0.330 below.)

The trial scales the part of the suction that the platform's rotation makes (the law's patch
forces at the patches' rotational velocities w x r alone; the law is linear in the velocity)
by beta, i.e. adds (beta - 1) times that wrench, evaluated at each step's start and held
through its RK4 stages, as qfrc_applied. beta = 1 is the default model; beta_bed and
beta_film are the two paths' shares, and "by path" gives each path its own (path_factor).
A second table scans a uniform beta between the paths' shares and the law's 1 on the two
5.5 V gallops (THRESHOLD_BETAS): how much of the law's tilt damping the flat gallop needs, to
set beside what the air gives. Its header prints that damping in physical units: the law's
pitch dashpot at contact, D_law = M omega alpha_z sum_k w_k x_k^2 (N m s/rad, the patches'
second moment along the travel), and the Winkler bed's in full contact, c sum_j w_j x_j^2.
With --air-inertia the trial runs the two 5.5 V gallops at beta_bed and by path (and, at the
central floor, beta 1) with the air's inertia in the gap added as well (AddedAir of
benchmarks/air_inertia_trial.py, at its estimate's strength 1 and its gap floors g_0 0.5,
0.25 and 1 A, the unknown air left between base and grains at rest): does the air's added
tilt inertia, ~1/g, hold the platform flat where the air's tilt damping does not?
Free joint, the default (Winkler) bed, seeds 0-2. Prints, per case, the speed, the longest
one-period run and its highest hop (O2: >= 10 periods within 2 A), the longest two-period
run (O4 on cornmeal at 3 V), hops per period and the tilt amplitude (O5: below 1 deg).
Touchdowns from the Winkler bed's points (any point below the plane), so runs can differ by
a period from the scorecard's recorder.

With --where the trial asks where the flat gallop needs the law's tilt damping: the two 5.5 V
gallops run with the bed's share on the patches on one side of a gap and the law's 1 on
the other (ShareByGap): the law's in contact only (patches at or below the bed, gap <= 0)
or in flight only (gap > 0), and the same split at the cutoff height h.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from air_inertia_trial import AddedAir, FilmInertia, square_integrals
from trial_common import LOCAL_LAW, command_line, finish, parse_args, per_seed_cells, step_gait

import hopper_mj
from hopper_mj.physics import aero
from hopper_mj.physics.params import HopperParams
from hopper_mj.physics.surface import height_above_bed_m

BETA_BED = 8.0 / 15.0  # the Darcy half-space's tilt share on a disc (docstring)
SEEDS = (0, 1, 2)
CASES: tuple[tuple[str, str, float, dict[str, Any]], ...] = (
    # (label, substrate, voltage_v, further overrides)
    ("poppy 5.5 V", "poppy", 5.5, {}), ("millet 5.5 V", "millet", 5.5, {}),
    ("cornmeal 3 V", "cornmeal", 3.0, {}),
    ("poppy 5.5 V, motor +10 mm along", "poppy", 5.5, {"motor_offset_m": (10e-3, 0.0)}))
THRESHOLD_CASES = CASES[:2]  # the two 5.5 V gallops
THRESHOLD_BETAS = (0.6, 0.7, 0.8, 0.9)  # between the bed's share and the law's 1
AIR_STRENGTH = 1.0  # the air-inertia trial's estimate
AIR_FLOORS_A = (0.5, 0.25, 1.0)  # its gap floors g_0 (A), the central one first


class ShareByGap:
    """The rotation's share ``below`` on patches with gap <= ``gap_a`` (A), ``above`` on
    the others (--where)."""

    __slots__ = ("below", "above", "gap_a")

    def __init__(self, below: float, above: float, gap_a: float):
        self.below, self.above, self.gap_a = below, above, gap_a

    def factor(self, gap_a: np.ndarray) -> np.ndarray:
        return np.where(gap_a <= self.gap_a, self.below, self.above)


Share = float | tuple[float, float] | ShareByGap  # uniform, by path, or split at a gap
WHERE_GAPS = ("0", "h")  # --where: the split at contact and at the cutoff height


def path_factor(gap_a: np.ndarray, h: float, beta_bed: float, beta_film: float) -> np.ndarray:
    """The rotation's share per patch when the bed's and the film's paths are scaled apart:
    the law's 1 / alpha = (1 + (z/h)^3) / alpha_0 becomes (1 / beta_bed + (z/h)^3 /
    beta_film) / alpha_0, so beta_bed at contact and beta_film far above h."""
    s = (np.maximum(gap_a, 0.0) / h) ** 3
    return (1.0 + s) / (1.0 / beta_bed + s / beta_film)


def scale_rotation_part(law: aero.AeroLaw, m: mujoco.MjModel, d: mujoco.MjData,
                        beta: Share) -> None:
    """Add (beta - 1) x the suction's part from the platform's rotation (the law's patch
    forces at the patches' rotational velocities alone; by path_factor per patch for a
    (beta_bed, beta_film) pair, by the patch's gap for a ShareByGap) to qfrc_applied."""
    body = law.body_id
    vel6 = np.empty(6)
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body, vel6, 0)
    xpos, xmat = d.xpos[body], d.xmat[body].reshape(3, 3)
    r, f = law.patch_forces(xpos, xmat, np.zeros(3), vel6[:3])  # rotation's part alone
    if isinstance(beta, (tuple, ShareByGap)):
        gap = height_above_bed_m(law.bed, (r + xpos[:, None]).T) / law.amplitude_m
        share = beta.factor(gap) if isinstance(beta, ShareByGap) else path_factor(
            gap, law.h, *beta)
        f = f * (share - 1.0)
    else:
        f = f * (beta - 1.0)
    mujoco.mj_applyFT(m, d, f.sum(axis=1), np.cross(r.T, f.T).sum(axis=0), xpos, body,
                      d.qfrc_applied)


def run_case(substrate: str, voltage_v: float, overrides: dict[str, Any],
             beta: Share, *, duration_s: float, seed: int,
             air_strength: float = 0.0, air_floor_a: float = AIR_FLOORS_A[0],
             film_inertia: bool = False,
             extra: Callable[[aero.AeroLaw, mujoco.MjModel, mujoco.MjData], None] | None = None
             ) -> dict[str, Any]:
    """One 3D run with the rotation's suction scaled by beta (1: the default model), or
    with beta = (beta_bed, beta_film) by path_factor patch by patch; ``air_strength`` > 0
    adds the air's inertia (AddedAir, gap floor ``air_floor_a`` in A); ``film_inertia``
    the film path's (FilmInertia, film_inertia_trial.py), after the tilt's scaling;
    ``extra(law, m, d)`` adds its own forces to qfrc_applied before each step."""
    p = HopperParams(substrate=substrate, voltage_v=voltage_v, **{**LOCAL_LAW, **overrides})
    hop = hopper_mj.Hopper(p, seed=seed)
    m, d = hop.model, hop.data
    law = aero.law_of(m)
    assert law is not None and law.winkler is not None, "the trial needs the Winkler bed"
    body = law.body_id
    pts = law.winkler.points[:, :3].T  # (3, m) platform frame
    n = int(round(duration_s / m.opt.timestep))
    omega, a = p.omega_rad_s, p.amplitude_m
    tau, gap_a, x_m, pitch = (np.empty(n) for _ in range(4))
    contact = np.empty(n, dtype=bool)
    air = AddedAir(p, m, air_strength, air_floor_a, square_integrals()) if air_strength else None
    film = FilmInertia(p, law, beta, square_integrals()) if film_inertia else None
    with hop.suction():
        # (no extra forward without the air)
        gap_m = hop.gap_m if air is not None or film is not None else 0.0
        for i in range(n):
            d.qfrc_applied[:] = 0.0
            if air is not None:
                air.apply(m, d, gap_m)
            if beta != 1.0:
                scale_rotation_part(law, m, d, beta)
            if film is not None:
                film.apply(m, d, gap_m)
            if extra is not None:
                extra(law, m, d)
            hop.step()  # raises SimulationDiverged, naming the time, if it goes unstable
            xmat = d.xmat[body].reshape(3, 3)
            lowest = d.xpos[body][2] + float((xmat[2] @ pts).min())
            gap_m = hop.gap_m
            tau[i], gap_a[i], x_m[i] = omega * d.time, gap_m / a, d.qpos[0]
            pitch[i], contact[i] = hop.pitch_rad, lowest < law.bed.height_m
    return step_gait(tau, gap_a, x_m, pitch, contact, omega)


def pitch_dashpots(substrate: str, voltage_v: float) -> tuple[float, float]:
    """(D_law, D_bed), N m s/rad: the law's pitch damping at contact, M omega alpha_z
    sum w_k x_k^2 over the patches, and the Winkler bed's in full contact, c sum w_j x_j^2."""
    law = aero.law_of(hopper_mj.Hopper(HopperParams(substrate=substrate, voltage_v=voltage_v,
                                                    **LOCAL_LAW)).model)
    assert law is not None and law.winkler is not None, "the trial needs the Winkler bed"
    pts = law.winkler.points
    d_law = law.mass_kg * law.omega_rad_s * law.alpha_z * float(
        law.patch_weight @ law.patch_pos_m[:, 0] ** 2)
    return d_law, law.winkler.damping_n_s_m * float(pts[:, 3] @ pts[:, 0] ** 2)


def film_share() -> float:
    """beta_film = 12 kappa_t / kappa_z on the square base (docstring)."""
    kappa_z, kappa_t = square_integrals()
    return 12.0 * kappa_t / kappa_z


def beta_label(beta: Share) -> str:
    if isinstance(beta, ShareByGap):
        return (f"{beta.below:.3g} at gap <= {beta.gap_a:.3g} A, {beta.above:.3g} above")
    return (f"{beta:.3g}" if not isinstance(beta, tuple)
            else f"by path ({beta[0]:.3g} bed, {beta[1]:.3g} film)")


TABLE_HEAD = ("| case | beta | speed (cm/s) | one-period run (periods) | its highest hop (A) | "
              "two-period run | hops per period | tilt (deg) |\n" + "|---" * 8 + "|\n")


def table(rows: list[dict[str, Any]]) -> str:
    """The rows' table, each cell per seed separated by /."""
    return TABLE_HEAD + "".join(
        f"| {r['case']} | {beta_label(r['beta'])} | {per_seed_cells(r['seeds'])} |\n"
        for r in rows)


def markdown(rows: list[dict[str, Any]], threshold_rows: list[dict[str, Any]],
             dashpots: dict[str, tuple[float, float]], beta_film: float, duration_s: float,
             command: str, *, air: bool = False) -> str:
    """The trial's document; with ``air`` the rows ran with the air's inertia and there is
    no threshold scan."""
    title = "The suction's tilt damping" + (" with the air's inertia" if air else "")
    head = (f"# {title}: a trial\n\nGenerated by `{command}` (method in its "
            "docstring); the reading is in docs/validation_reading.md.\n\n"
            f"beta_bed = {BETA_BED:.3f}, beta_film = {beta_film:.3f}; {duration_s:g} s, free "
            f"joint, the default bed, seeds {', '.join(map(str, SEEDS))} (per seed, "
            "separated by /). beta = 1 is the default model; \"by path\" scales each patch's "
            "part by beta_bed in contact and beta_film far above the cutoff height "
            "(path_factor).\n\n")
    if air:
        head += (f"Every run adds the air's inertia in the gap (AddedAir at strength "
                 f"{AIR_STRENGTH:g}, the gap floor g_0 in the case), so beta = 1 is the "
                 "default model with it.\n\n")
        return head + table(rows)
    scan = ("\n## The share the flat gallop needs\n\nA uniform beta between the bed's share "
            "and the law's 1. Pitch dashpots (N m s/rad): "
            + "; ".join(f"{label}: the law's at contact D_law = {d_law:.3g}, the Winkler "
                        f"bed's in full contact {d_bed:.3g}"
                        for label, (d_law, d_bed) in dashpots.items())
            + ".\n\n")
    return head + table(rows) + scan + table(threshold_rows)


def where_markdown(rows: list[dict[str, Any]], duration_s: float, command: str) -> str:
    """--where: the two 5.5 V gallops with the law's tilt damping on one side of a gap."""
    return (f"# Where the flat gallop needs the law's tilt damping: a trial\n\nGenerated by "
            f"`{command}` (method in its docstring); the reading is in "
            "docs/validation_reading.md.\n\n"
            f"beta_bed = {BETA_BED:.3f}; {duration_s:g} s, free joint, the default bed, seeds "
            f"{', '.join(map(str, SEEDS))} (per seed, separated by /). Each run gives the law's "
            "tilt damping (beta 1) to the patches on one side of a gap (per patch, A) and the "
            "bed's share to the others; the tables of docs/tilt_film.md have both beds at "
            "beta 1 and at beta_bed everywhere.\n\n" + table(rows))


def main(argv: list[str] | None = None) -> None:
    args = parse_args(__doc__, argv, {"--air-inertia": "the 5.5 V gallops with the air's "
                                      "inertia as well (the docstring)",
                                      "--where": "the law's tilt damping in contact or in "
                                      "flight only (the docstring)"})
    beta_film = film_share()
    betas: tuple[float | tuple[float, float], ...] = (1.0, BETA_BED, beta_film,
                                                       (BETA_BED, beta_film))
    air_strength = AIR_STRENGTH if args.air_inertia else 0.0

    def scan(cases: tuple[tuple[str, str, float, dict[str, Any]], ...],
             case_betas: tuple[float | tuple[float, float], ...],
             floor_a: float = AIR_FLOORS_A[0]) -> list[dict[str, Any]]:
        rows = []
        for label, substrate, voltage_v, overrides in cases:
            if air_strength:
                label += f", g_0 {floor_a:g} A"
            for beta in case_betas:
                t0 = time.perf_counter()
                seeds = [run_case(substrate, voltage_v, overrides, beta,
                                  duration_s=args.duration_s, seed=s, air_strength=air_strength,
                                  air_floor_a=floor_a) for s in SEEDS]
                rows.append({"case": label, "beta": beta, "seeds": seeds})
                print(f"  {label}, beta {beta_label(beta)}: one-period "
                      f"{[s['period1_periods'] for s in seeds]}, tilt "
                      f"{[round(s['tilt_deg'], 2) for s in seeds]}, "
                      f"{time.perf_counter() - t0:.1f} s", flush=True)
        return rows

    if args.where:
        rows = []
        for label, substrate, voltage_v, overrides in THRESHOLD_CASES:
            h = HopperParams(substrate=substrate, voltage_v=voltage_v).resolved_h_m
            for split in WHERE_GAPS:
                gap_a = 0.0 if split == "0" else h
                for beta in (ShareByGap(1.0, BETA_BED, gap_a), ShareByGap(BETA_BED, 1.0, gap_a)):
                    rows += scan(((label, substrate, voltage_v, overrides),), (beta,))
        command = command_line("tilt_film_trial", args.out, "--where")
        finish(where_markdown(rows, args.duration_s, command), args.out)
        return
    if args.air_inertia:
        rows = scan(THRESHOLD_CASES, (1.0, BETA_BED, (BETA_BED, beta_film)))
        for floor_a in AIR_FLOORS_A[1:]:
            rows += scan(THRESHOLD_CASES, (BETA_BED, (BETA_BED, beta_film)), floor_a)
        command = command_line("tilt_film_trial", args.out, "--air-inertia")
        finish(markdown(rows, [], {}, beta_film, args.duration_s, command, air=True), args.out)
        return
    rows, threshold_rows = scan(CASES, betas), scan(THRESHOLD_CASES, THRESHOLD_BETAS)
    dashpots = {label: pitch_dashpots(substrate, voltage_v)
                for label, substrate, voltage_v, _ in THRESHOLD_CASES}
    command = command_line("tilt_film_trial", args.out)
    finish(markdown(rows, threshold_rows, dashpots, beta_film, args.duration_s, command),
           args.out)


if __name__ == "__main__":
    main()
