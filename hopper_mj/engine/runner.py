"""Run the MuJoCo hopper and record a :class:`~hopper_mj.engine.trajectory.Trajectory`.

``simulate(substrate="poppy", voltage_v=5.5, duration_s=0.3, seed=0)`` builds the model
from :class:`~hopper_mj.physics.params.HopperParams`, installs the suction callback (after
compiling, MuJoCo issue #1014), steps it, checks every sample for divergence, and returns
the record. The same inputs and seed give bit-identical results.

Built on the step API (:mod:`hopper_mj.engine.stepper`): a plan holds a
:class:`~hopper_mj.engine.stepper.Stepper` (its model, seeded start and bed), and
:func:`advance` moves the plans' steppers by :func:`~hopper_mj.engine.stepper.rollout`
chunks, recording every step's sensors; a finished plan's stepper stands at the run's end.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from hopper_core.validate import check_int, check_real, check_types, type_hints
from hopper_mj.engine import stepper as engine_stepper
from hopper_mj.engine.stepper import STATE_SPEC, Stepper
from hopper_mj.engine.trajectory import Trajectory
from hopper_mj.errors import LeftTheBed, SimulationDiverged
from hopper_mj.physics import aero, callback
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import FIELDS, HopperParams
from hopper_mj.physics.surface import BedSurface

DEFAULT_DURATION_S = 0.3  # simulate()'s
DEFAULT_SAMPLE_HZ = 10_000.0  # >= 35 samples per motor period at 285 Hz; 10x a 1000 fps video
MIN_FLIGHT_HEIGHT_A = 0.01
"""A flight whose base rises less than this (units of A) above the bed is not a hop: the
contact's chatter and rattle (docs/crosscheck/README.md)."""
RUN_KEYS = ("duration_s", "seed", "sample_hz")
SIMULATE_KEYS = FIELDS + RUN_KEYS  # every keyword simulate() accepts (the CLI checks these)


def split_kwargs(kwargs: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(params fields, run options) of ``simulate``'s keywords; unknown keys raise."""
    unknown = sorted(set(kwargs) - set(SIMULATE_KEYS))
    if unknown:
        raise ValueError(f"unknown parameter(s) {', '.join(unknown)}; valid: "
                         f"{', '.join(SIMULATE_KEYS)}")
    return ({k: v for k, v in kwargs.items() if k in FIELDS},
            {k: v for k, v in kwargs.items() if k in RUN_KEYS})


class Recorder:
    """The sampled arrays of one run, filled from the rollout's states and sensor rows.

    Every recorded quantity but qpos/qvel comes from the model's sensors
    (:func:`hopper_mj.physics.model._add_sensors`), which MuJoCo evaluates inside each step for the
    state at its start; so sample i (state i k) reads the sensor row of step i k. Nothing
    is recomputed in Python except the base-centre gap (one vectorised rotation and the
    one height function, :func:`hopper_mj.physics.bed.height_above_bed_m`) and, on the
    Winkler bed (whose force MuJoCo's contact sensor does not see), the bed's force from
    the recorded pose and velocity (:meth:`hopper_mj.physics.aero.AeroLaw.bed_net_force_n`,
    or its C twin :func:`hopper_mj.physics.native.bed_net_force_n` when the run steps with
    the native law).
    """

    def __init__(self, model: mujoco.MjModel, params: HopperParams, n_samples: int):
        self.m, self.p = model, params
        self.bed = BedSurface.from_model(model)
        self.law = aero.law_of(model)
        self.half_thickness_m = 0.5 * params.platform_thickness_m
        self.sensor = {}
        for i in range(model.nsensor):
            sn = model.sensor(i)
            self.sensor[sn.name] = slice(int(sn.adr[0]), int(sn.adr[0] + sn.dim[0]))
        self.qpos = slice(1, 1 + model.nq)  # mjSTATE_FULLPHYSICS: time, qpos, qvel, ...
        self.qvel = slice(1 + model.nq, 1 + model.nq + model.nv)
        # the platform's linear velocity in the state: free joint vx, vy, vz; planar vx, vz
        self.root_vel = slice(self.qvel.start, self.qvel.start + (3 if params.joint == "free"
                                                                    else 2))
        n = n_samples
        self.cols: dict[str, np.ndarray] = {
            "time_s": np.empty(n), "pos_m": np.empty((n, 3)), "quat": np.empty((n, 4)),
            "vel_m_s": np.empty((n, 3)), "ang_vel_rad_s": np.empty((n, 3)),
            "gap_m": np.empty(n), "led_pos_m": np.empty((n, 3)),
            "rotor_phase_rad": np.empty(n), "rotor_rate_rad_s": np.empty(n),
            "in_contact": np.zeros(n, dtype=bool), "normal_force_n": np.zeros(n),
            "qpos": np.empty((n, model.nq)), "qvel": np.empty((n, model.nv)),
        }

    def base_gap_m(self, pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
        """Height (signed) of the base's bottom-face centre above the bed, for poses (n, 3),
        (n, 4) (:func:`hopper_mj.engine.stepper.base_gap_m`)."""
        return engine_stepper.base_gap_m(self.bed, self.half_thickness_m, pos, quat)

    def bed_force_n(self, sensors: np.ndarray, native: bool = False) -> np.ndarray | None:
        """The bed's net force on the mechanism per sensor row (n, 3; N, world), None
        without a bed (:func:`hopper_mj.engine.stepper.bed_force_rows`; ``native``: the
        library evaluates it, as it does the law the run steps with)."""
        return engine_stepper.bed_force_rows(self.law, self.sensor, sensors,
                                             self.m if native else None)

    @staticmethod
    def touching(force: np.ndarray | None, n_rows: int) -> np.ndarray:
        """Whether the bed pushes on the mechanism, per row of :meth:`bed_force_n` (None: no
        bed): its force is nonzero (a contact found but separating, or inside a penetration
        it is leaving, is not touching)."""
        return np.zeros(n_rows, dtype=bool) if force is None else np.any(force != 0, 1)

    def row_gaps_m(self, sensors: np.ndarray) -> np.ndarray:
        """:meth:`base_gap_m` of the poses in sensor rows (n, nsensordata)."""
        sn = self.sensor
        return self.base_gap_m(sensors[:, sn["platform_pos"]], sensors[:, sn["platform_quat"]])

    def record(self, idx: np.ndarray, states: np.ndarray, sensors: np.ndarray,
               force: np.ndarray | None) -> None:
        """Store samples ``idx`` from their states (rows, mjSTATE_FULLPHYSICS), the sensor
        rows computed for those states and the bed's force in them (:meth:`bed_force_n`)."""
        c, sn = self.cols, self.sensor
        c["time_s"][idx] = states[:, 0]
        c["qpos"][idx] = states[:, self.qpos]
        c["qvel"][idx] = states[:, self.qvel]
        c["pos_m"][idx] = sensors[:, sn["platform_pos"]]
        c["quat"][idx] = sensors[:, sn["platform_quat"]]
        c["vel_m_s"][idx] = sensors[:, sn["platform_linvel"]]
        c["ang_vel_rad_s"][idx] = sensors[:, sn["platform_angvel"]]
        c["led_pos_m"][idx] = sensors[:, sn["led_pos"]]
        c["rotor_phase_rad"][idx] = sensors[:, sn["rotor_phase"]][:, 0]
        c["rotor_rate_rad_s"][idx] = sensors[:, sn["rotor_rate"]][:, 0]
        c["gap_m"][idx] = self.base_gap_m(c["pos_m"][idx], c["quat"][idx])
        if force is not None:
            c["in_contact"][idx] = np.any(force != 0, axis=1)
            c["normal_force_n"][idx] = force[:, 2]  # world z of the net bed force


def _warnings(d: mujoco.MjData) -> dict[str, int]:
    return engine_stepper.warning_counts(d)


def debounce(takeoffs: Sequence[float], touchdowns: Sequence[float],
             touchdown_apex_m: Sequence[float], min_height_m: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """Drop the flights (a takeoff and the touchdown after it) whose highest base-centre gap,
    ``touchdown_apex_m`` (one per touchdown: the flight it ends), stays below
    ``min_height_m``: a contact's chatter and rattle are not hops. Events alternate; a flight
    still airborne at the end is kept."""
    td = np.asarray(touchdowns, dtype=float)
    apex = np.asarray(touchdown_apex_m, dtype=float)
    drop_td = np.zeros(len(td), dtype=bool)
    keep_to = []
    for t_up in takeoffs:
        j = int(np.searchsorted(td, t_up, side="right"))
        if j < len(td) and apex[j] < min_height_m:
            drop_td[j] = True
        else:
            keep_to.append(t_up)
    return np.array(keep_to, dtype=float), td[~drop_td]


def initial_data(model: mujoco.MjModel, params: HopperParams, seed: int | None
                 ) -> tuple[mujoco.MjData, float]:
    """MjData at the start keyframe plus the seeded jitter; returns (data, rotor phase0)
    (:func:`hopper_mj.engine.stepper.start_data`)."""
    return engine_stepper.start_data(model, params, seed)


MAX_SPEED_A_OMEGA = 100.0
"""A platform faster than this (units of A omega; a launch is ~1) has left the physics."""
MAX_GAP_GAMMA_A = 50.0
"""... and so has one higher above the bed than its start gap plus this many (Gamma + 1) A
(a launch at A omega reaches Gamma A / 2, Sec. 2.1)."""
CHUNK_STEPS = 4000  # steps per rollout call: bounds memory (~nstate x 8 B x this per run)


@dataclass
class RunPlan:
    """One simulation set up for :func:`advance`: its stepper (model, start), the state
    the next chunk starts from, and the record."""

    params: HopperParams
    model: mujoco.MjModel
    seed: int | None
    steps_per_sample: int
    n_samples: int
    state: np.ndarray  # full physics state the next chunk starts from (the stepper is set to it)
    ctrl: np.ndarray
    phase0: float
    recorder: Recorder
    contact: bool | None  # bed contact at the last step absorbed (None: not started)
    stepper: Stepper
    takeoffs: list[float] = field(default_factory=list)
    touchdowns: list[float] = field(default_factory=list)
    touchdown_apex_m: list[float] = field(default_factory=list)  # the flight each one ends
    flight_apex_m: float = -math.inf  # highest gap of the flight under way
    label: str = "the run"  # how errors name it (a batch numbers its runs)

    @property
    def n_steps(self) -> int:
        """Steps of the run; the engine rolls one more, for the last sample's sensors."""
        return (self.n_samples - 1) * self.steps_per_sample


def check_run_options(params: HopperParams, *, duration_s: float = DEFAULT_DURATION_S,
                      seed: int | None = 0, sample_hz: float | None = None
                      ) -> tuple[float, float]:
    """(duration_s, sample rate) of a run of ``params``, checked: types, then ranges."""
    check_types({"params": params, "duration_s": duration_s, "seed": seed,
                 "sample_hz": sample_hz}, type_hints(check_run_options))
    # at least one step, and at least one sample a second (a rarer one overflows the step
    # count between samples)
    duration_s = check_real("duration_s", duration_s, lo=hm.resolved_timestep_s(params), hi=3600,
                            bounded_by="timestep_s")
    rate = DEFAULT_SAMPLE_HZ if sample_hz is None else check_real(
        "sample_hz", sample_hz, lo=1.0, hi=(1 + 1e-9) / hm.resolved_timestep_s(params),
        bounded_by="timestep_s")
    if seed is not None:
        check_int("seed", seed, lo=0)
    return duration_s, rate


def plan(params: HopperParams, *, duration_s: float, seed: int | None = 0,
         sample_hz: float | None = None, model: mujoco.MjModel | None = None) -> RunPlan:
    """Validate the run options, make the stepper (the model, its bed from the run's seed,
    the seeded start state) and the record."""
    check_types({"model": model}, type_hints(plan))
    duration_s, rate = check_run_options(params, duration_s=duration_s, seed=seed,
                                         sample_hz=sample_hz)
    stepper = Stepper(params, seed=seed, model=model)
    m = stepper.model
    dt = m.opt.timestep
    k = max(1, round(1.0 / (rate * dt)))
    n_samples = engine_stepper.steps_for(duration_s, dt) // k + 1
    rec = Recorder(m, stepper.params, n_samples)
    return RunPlan(params=stepper.params, model=m, seed=seed, steps_per_sample=k,
                   n_samples=n_samples, state=stepper.state, ctrl=stepper.ctrl.copy(),
                   phase0=stepper.phase0_rad, recorder=rec, contact=None, stepper=stepper)


def advance(plans: Sequence[RunPlan], *, nthread: int = 0, native: bool | None = None,
            progress: bool = False) -> None:
    """Run every plan to its end, in chunks of :data:`CHUNK_STEPS` steps of mujoco.rollout.

    All plans must have the same number of steps and models of one size (as
    :func:`hopper_mj.engine.batch.simulate_many` groups them). ``nthread`` 0 steps in this thread;
    more needs the native suction callback (a Python callback holds the GIL). A chunk's
    per-step contact sensor gives the takeoff/touchdown times (the sensor reads the state
    at the start of each step); every ``steps_per_sample`` steps the state is recorded.
    Raises SimulationDiverged naming when, and what to change, on a non-finite state or a
    rollout stopped by MuJoCo's instability check. ``progress`` shows a bar of simulated
    time.
    """
    from mujoco import rollout

    check_types({"nthread": nthread, "native": native, "progress": progress},
                type_hints(advance))
    n_steps = {p.n_steps for p in plans}
    if len(n_steps) != 1:
        raise ValueError(f"plans have different step counts {sorted(n_steps)}; group them")
    total = n_steps.pop()
    models = [p.model for p in plans]
    nthread = max(0, int(nthread))
    datas = [mujoco.MjData(models[0]) for _ in range(max(1, nthread))]
    dt = models[0].opt.timestep
    steppers = [p.stepper for p in plans]
    done = 0
    bar = _time_bar(total * dt, len(plans)) if progress else None
    with callback.installed(*models, native=native), rollout.Rollout(nthread=nthread) as pool:
        native_law = callback.active_kind() == "native"  # the recorder's bed force too
        while done <= total:  # one step past the end: the sensors of the final state
            nstep = min(CHUNK_STEPS, total + 1 - done)
            for p in plans:  # each chunk starts where the plan says
                p.stepper.state = p.state
                p.stepper.ctrl[:] = p.ctrl
            states, sensors = engine_stepper.rollout(steppers, nstep, pool, datas)
            t0 = float(plans[0].state[0])
            warn: dict[str, int] = {}
            for d in datas:
                warn.update(_warnings(d))
            for p, st, se in zip(plans, states, sensors, strict=True):
                _absorb(p, st, se, done, dt, warn, native_law)
            if warn:  # not attributable to one run when several share a thread's data
                _warned(plans, t0, t0 + nstep * dt, warn)
            done += nstep
            if bar is not None:
                bar.update(round(min(done, total) * dt - bar.n, 9))
    if bar is not None:
        bar.close()


def _time_bar(total_s: float, n_runs: int):
    from tqdm import tqdm

    return tqdm(total=round(total_s, 9), unit="sim s", desc=f"simulating {n_runs} run(s)",
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.3f}/{total:.3f} sim s "
                "[{elapsed}<{remaining}]", dynamic_ncols=True)


def _absorb(p: RunPlan, states: np.ndarray, sensors: np.ndarray, done: int, dt: float,
            warn: dict[str, int], native_law: bool) -> None:
    """Take one chunk of a plan's rollout (steps done .. done + len - 1): check it, find the
    contact events, record the samples. Sensor row j describes the state at the start of
    step done + j: the chunk's initial state for j = 0, else states[j - 1]. ``warn``: the
    MuJoCo warnings of the chunk (named if this run stalled); ``native_law``: the bed's
    force from the native library (the run steps with it)."""
    begin = np.concatenate([p.state[None, :], states[:-1]])  # the state each row describes
    bad = ~np.isfinite(states).all(axis=1)
    stalled = states[:, 0] - begin[:, 0] <= 0  # rollout stops a diverged run
    if bad.any() or stalled.any():
        seen = ", ".join(f"{k} x{v}" for k, v in warn.items())
        _diverged(p, float(begin[int(np.argmax(bad | stalled)), 0]),
                  "non-finite or stalled state" + (f"; MuJoCo warned {seen}" if seen else ""))
    speed = np.linalg.norm(states[:, p.recorder.root_vel], axis=1)
    aw = p.params.amplitude_m * p.params.omega_rad_s
    if speed.max() > MAX_SPEED_A_OMEGA * aw:
        fast = int(np.argmax(speed > MAX_SPEED_A_OMEGA * aw))
        _diverged(p, float(states[fast, 0]), f"platform speed {speed[fast]:.3g} m/s = "
                  f"{speed[fast] / aw:.3g} A omega, beyond {MAX_SPEED_A_OMEGA:g} A omega")
    force = p.recorder.bed_force_n(sensors, native_law)  # every row's, once: events and samples
    if hm.CONTACT_SENSOR in p.recorder.sensor:
        _contact_events(p, sensors, force, begin[:, 0])
    k = p.steps_per_sample
    rows = np.arange((-done) % k, len(states), k)  # rows whose step is a multiple of k
    rows = rows[(done + rows) // k < p.n_samples]
    if rows.size:
        idx = (done + rows) // k
        p.recorder.record(idx, begin[rows], sensors[rows],
                          None if force is None else force[rows])
        gap = p.recorder.cols["gap_m"][idx]
        bound = (p.params.initial_gap_m
                 + MAX_GAP_GAMMA_A * (p.params.gamma + 1) * p.params.amplitude_m)
        if np.any(gap > bound):
            high = int(np.argmax(gap > bound))
            _diverged(p, float(begin[rows[high], 0]), f"base {gap[high]:.3g} m above the bed, "
                      f"beyond the start gap + {MAX_GAP_GAMMA_A:g} (Gamma + 1) A = {bound:.3g} m")
        if p.params.bed == "heightfield":
            _check_on_bed(p, p.recorder.cols["pos_m"][idx], begin[rows, 0])
    p.state = states[-1].copy()


def _check_on_bed(p: RunPlan, pos_m: np.ndarray, times_s: np.ndarray) -> None:
    """LeftTheBed when the base's footprint (its half-diagonal about the origin) leaves
    the heightfield, x in [-bed_behind_m, bed_length_m - bed_behind_m], |y| <= width / 2."""
    q = p.params
    reach = 0.5 * math.hypot(q.platform_length_m, q.platform_width_m)
    x_lo, x_hi = -q.bed_behind_m + reach, q.bed_length_m - q.bed_behind_m - reach
    y_hi = 0.5 * q.bed_width_m - reach
    off = (pos_m[:, 0] < x_lo) | (pos_m[:, 0] > x_hi) | (np.abs(pos_m[:, 1]) > y_hi)
    if off.any():
        i = int(np.argmax(off))
        raise LeftTheBed(
            f"{p.label} left its heightfield bed at t = {times_s[i]:.6g} s (platform at x = "
            f"{pos_m[i, 0]:.4g} m, y = {pos_m[i, 1]:.4g} m; the footprint must stay within x "
            f"in [{x_lo:.4g}, {x_hi:.4g}] m and |y| <= {y_hi:.4g} m): lengthen bed_length_m "
            f"(now {q.bed_length_m:g}) or bed_width_m (now {q.bed_width_m:g}), or shorten "
            "duration_s", time_s=float(times_s[i]))


def _remedy(params: HopperParams) -> str:
    return (f"timestep_s={hm.resolved_timestep_s(params):g}, solref_timeconst_s="
            f"{params.resolved_solref_timeconst_s:g}, alpha_x={params.alpha_x:g}, alpha_z="
            f"{params.resolved_alpha_z:g}; try a smaller timestep_s (e.g. "
            f"{hm.resolved_timestep_s(params) / 2:g}), a larger solref_timeconst_s or smaller "
            "alpha_x/alpha_z")


def _contact_events(p: RunPlan, sensors: np.ndarray, force: np.ndarray | None,
                    times: np.ndarray) -> None:
    """The contact transitions of a chunk (sensor rows, the bed's force in them, each row's
    state time) and the apex of each flight (its base-centre gap, per step)."""
    found = p.recorder.touching(force, len(sensors))
    start = found[0] if p.contact is None else p.contact
    edges = np.flatnonzero(found != np.concatenate([[start], found[:-1]]))
    gaps = p.recorder.row_gaps_m(sensors) if not found.all() else None
    for a, b in zip([0, *edges], [*edges, len(found)], strict=True):
        if a < b and not found[a] and gaps is not None:  # rows a..b-1 in flight
            p.flight_apex_m = max(p.flight_apex_m, float(gaps[a:b].max()))
        if b < len(found):
            if found[b]:  # touchdown
                p.touchdowns.append(float(times[b]))
                p.touchdown_apex_m.append(p.flight_apex_m)
            else:  # takeoff
                p.takeoffs.append(float(times[b]))
                p.flight_apex_m = -math.inf
    p.contact = bool(found[-1])


def _diverged(p: RunPlan, time_s: float, what: str = "non-finite or stalled state") -> None:
    raise SimulationDiverged(
        f"{p.label} went unstable at t = {time_s:.6g} s ({what}) with {_remedy(p.params)}",
        time_s=float(time_s))


def _warned(plans: Sequence[RunPlan], t0: float, t1: float, warn: dict[str, int]) -> None:
    """MuJoCo warned while stepping these runs (their threads share MjData, so the warning
    names all of them): contact or constraint buffers full, or bad accelerations."""
    what = ", ".join(f"{k} x{v}" for k, v in warn.items())
    who = plans[0].label if len(plans) == 1 else (
        f"one of {len(plans)} runs ({', '.join(p.label for p in plans[:4])}"
        f"{', ...' if len(plans) > 4 else ''})")
    full = any(k in warn for k in ("mjWARN_CONTACTFULL", "mjWARN_CNSTRFULL"))
    raise SimulationDiverged(
        f"MuJoCo warned ({what}) in {who} between t = {t0:.6g} and {t1:.6g} s; "
        + ("raise the model's memory (MjSpec.memory) or simplify the bed contact"
           if full else f"with {_remedy(plans[0].params)}"), time_s=t0)


def finish(p: RunPlan) -> Trajectory:
    """The :class:`Trajectory` of a plan that :func:`advance` has run."""
    params, cols = p.params, p.recorder.cols
    err = cols["rotor_phase_rad"] - params.omega_rad_s * cols["time_s"] - p.phase0
    stats = {
        "n_steps": p.n_steps, "steps_per_sample": p.steps_per_sample,
        "phase0_rad": p.phase0,
        "max_phase_error_rad": float(np.max(np.abs(err))) if params.drive == "constant"
        else math.nan,
        "min_gap_m": float(np.min(cols["gap_m"][1:])) if p.n_samples > 1 else math.nan,
        "raw_contact_transitions": len(p.takeoffs) + len(p.touchdowns),
    }
    takeoff_s, touchdown_s = debounce(p.takeoffs, p.touchdowns, p.touchdown_apex_m,
                                      MIN_FLIGHT_HEIGHT_A * params.amplitude_m)
    return Trajectory(**cols, takeoff_s=takeoff_s, touchdown_s=touchdown_s, params=params,
                      seed=p.seed, sample_hz=1.0 / (p.steps_per_sample * p.model.opt.timestep),
                      stats=stats)


def run(params: HopperParams, *, duration_s: float, seed: int | None = 0,
        sample_hz: float | None = None, model: mujoco.MjModel | None = None,
        native: bool | None = None, progress: bool = False) -> Trajectory:
    """Simulate ``params`` for ``duration_s`` and return the sampled :class:`Trajectory`.

    Contact transitions (takeoff/touchdown) are detected at every step; everything else is
    sampled every round(1 / (sample_hz dt)) steps. ``native`` picks the suction callback
    (None: the compiled one where it loads). Raises SimulationDiverged on an unstable or
    non-finite state, naming the time and what to change.
    """
    check_types({"native": native, "progress": progress}, type_hints(run))  # before building
    p = plan(params, duration_s=duration_s, seed=seed, sample_hz=sample_hz, model=model)
    advance([p], native=native, progress=progress)
    return finish(p)


def simulate(*, duration_s: float = DEFAULT_DURATION_S, seed: int | None = 0,
             sample_hz: float | None = None, progress: bool = False, **params: Any
             ) -> Trajectory:
    """Build and run the hopper: ``simulate(substrate="poppy", voltage_v=5.5)``.

    Keywords are :class:`HopperParams` fields (substrate, voltage_v or frequency_hz, bed,
    alpha_x, joint, drive, ...) plus ``duration_s``, ``seed`` (initial phase/height jitter,
    and the heightfield bed unless ``bed_seed`` is given; None for none), ``sample_hz`` and
    ``progress`` (a bar of simulated time). Returns a :class:`Trajectory`.
    """
    fields, _ = split_kwargs(params)
    return run(HopperParams(**fields), duration_s=duration_s, seed=seed, sample_hz=sample_hz,
               progress=progress)


def build_model(**params: Any) -> mujoco.MjModel:
    """The compiled MjModel of ``HopperParams(**params)`` (same keywords as simulate).

    Its suction, and on the granular plane beds the bed itself (the Winkler bed), are the
    passive callback's: step it inside ``hopper_mj.physics.callback.installed(model)`` (or
    through :class:`hopper_mj.Hopper` / :func:`simulate`). A plain ``mujoco.mj_step``
    outside it has no suction and, there, no bed: the platform falls through the plane."""
    fields, _ = split_kwargs(params)
    return hm.build_model(HopperParams(**fields))


__all__ = ["SIMULATE_KEYS", "STATE_SPEC", "build_model", "run", "simulate"]
