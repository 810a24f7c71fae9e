"""The step API: one hopper you advance step by step, in the style of dm_control's Physics.

    stepper = Stepper(HopperParams(drive="dc", voltage_v=5.5))
    stepper.reset(seed=0)
    stepper.step(500)                  # 500 timesteps, the suction installed for them
    stepper.gap_m, stepper.pitch_rad, stepper.speed_m_s, stepper.rotor_phase_rad
    stepper.voltage_v = 4.0            # the DC motor's voltage, a control, mid-run
    stepper.step(500)

:class:`Stepper` owns the compiled model and one ``MjData``; :meth:`Stepper.step` calls
``mj_step`` with the suction law installed (:mod:`hopper_mj.physics.callback`; a model that
carries the "hopper.suction" plugin gets it from the plugin instead), and checks the state
afterwards. The named state is read from the model's own sensors (the ones
:func:`hopper_mj.simulate` records), computed by ``mj_forward`` on first access after a
step (or after any change to the state or controls, made here or directly on ``data``).
:func:`rollout` advances many steppers at once through ``mujoco.rollout`` (threads),
returning every step's state and sensors: :mod:`hopper_mj.engine.runner` (``simulate``) is
built on it. ``mj_step`` and ``mujoco.rollout`` give bit-identical states (warm start is
off), so a stepped run and a simulated one agree exactly (tests/test_stepper.py).

The public ``hopper_mj.Hopper`` is this class plus ``render()`` (:mod:`hopper_mj.hopper`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Iterator, Sequence
from typing import Any

import mujoco
import numpy as np

from hopper_core import paper
from hopper_core.validate import check_int, check_types, type_hints
from hopper_mj.engine.trajectory import attitude_rad
from hopper_mj.errors import SimulationDiverged
from hopper_mj.physics import aero, callback, native
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams
from hopper_mj.physics.surface import BedSurface, height_above_bed_m

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
_KEY_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION  # what the sensors depend on
PHASE_JITTER_RAD = 1e-3  # half-width of the seeded initial rotor-phase jitter
GAP_JITTER_M = 1e-6  # half-width of the seeded initial height jitter
MAX_STEPS_PER_CALL = 10**8  # one step() call: ~30 min of simulated time at 2e-5 s


def params_for_seed(params: HopperParams, seed: int | None) -> HopperParams:
    """``params`` with the heightfield's ``bed_seed`` taken from the run's ``seed`` when it
    is None (a plane needs none): the same rule for a stepper and for ``simulate``."""
    if params.bed != "plane" and params.bed_seed is None:
        return dataclasses.replace(params, bed_seed=0 if seed is None else seed)
    return params


def start_data(model: mujoco.MjModel, params: HopperParams, seed: int | None,
               data: mujoco.MjData | None = None) -> tuple[mujoco.MjData, float]:
    """``data`` (a new MjData if None) at the start keyframe plus the seeded jitter of the
    rotor phase (and, with the constant drive, its phase reference) and of the start height;
    returns (data, rotor phase at t = 0). ``seed=None``: no jitter."""
    d = mujoco.MjData(model) if data is None else data
    mujoco.mj_resetDataKeyframe(model, d, model.key(hm.KEYFRAME).id)
    phase0 = params.phi0_rad
    if seed is not None:
        rng = np.random.default_rng(seed)
        dq = float(rng.uniform(-PHASE_JITTER_RAD, PHASE_JITTER_RAD))
        dz = float(rng.uniform(-GAP_JITTER_M, GAP_JITTER_M))
        q = model.jnt_qposadr[model.joint(hm.HINGE).id]
        d.qpos[q] += dq
        if params.drive == "constant":
            d.act[0] += dq
        d.qpos[2 if params.joint == "free" else 1] += dz
        phase0 += dq
    mujoco.mj_forward(model, d)
    return d, phase0


def base_gap_m(bed: BedSurface, half_thickness_m: float, pos: np.ndarray,
               quat: np.ndarray) -> np.ndarray:
    """Height (signed) of the base's bottom-face centre above the bed, for platform poses
    ``pos`` (n, 3) and ``quat`` (n, 4): the centre is pos - T/2 R e_z."""
    ez = aero.quat_z_axis(quat)
    return height_above_bed_m(bed, np.asarray(pos) - half_thickness_m * ez, clip=False)


def bed_force_rows(law: aero.AeroLaw | None, sensor: dict[str, slice], rows: np.ndarray,
                   native_model: mujoco.MjModel | None = None) -> np.ndarray | None:
    """The bed's net force on the mechanism (n, 3; N, world) in sensor rows (n,
    nsensordata): the Winkler bed's from the law where the model carries it (MuJoCo's
    contact is off there), else MuJoCo's contact sensor; None without a bed. Given
    ``native_model`` (the rows' model, its native law installed), the Winkler bed's force is
    the library's (:func:`hopper_mj.physics.native.bed_net_force_n`: the Python law's to
    rounding, within 1e-14 of the largest force; tests/test_winkler_bed.py)."""
    if law is not None and law.winkler is not None and law.bed.kind != "none":
        pose = (rows[:, sensor["platform_pos"]], rows[:, sensor["platform_quat"]],
                rows[:, sensor["platform_linvel"]], rows[:, sensor["platform_angvel"]])
        force = None if native_model is None else native.bed_net_force_n(native_model, *pose)
        return law.bed_net_force_n(*pose) if force is None else force
    if hm.CONTACT_SENSOR not in sensor:
        return None
    return rows[:, sensor[hm.CONTACT_SENSOR]][:, 1:4]


def warning_counts(data: mujoco.MjData) -> dict[str, int]:
    """MuJoCo's warnings raised in ``data`` so far, by name (only those raised)."""
    numbers = data.warning.number
    return {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(numbers) if n}


class Stepper:
    """One hopper, advanced step by step (SI units; see the module docstring).

    ``Stepper(params)`` or ``Stepper(**HopperParams fields)``; ``seed`` (default 0) seeds
    the start (:meth:`reset`) and, on a heightfield with ``bed_seed=None``, the bed (fixed
    for the stepper's life: :meth:`reset` with another seed re-jitters the start only).
    ``model`` uses a compiled model of these params instead of building one (for example
    one that carries the "hopper.suction" plugin); ``native`` picks the suction callback as
    in :func:`hopper_mj.physics.callback.installed`.
    """

    def __init__(self, params: HopperParams | None = None, *, seed: int | None = 0,
                 model: mujoco.MjModel | None = None, native: bool | None = None,
                 **fields: Any):
        if params is not None and fields:
            raise ValueError("give either params or HopperParams fields as keywords, not both")
        check_types({"params": params, "seed": seed, "model": model, "native": native},
                    type_hints(Stepper.__init__))
        if seed is not None:
            check_int("seed", seed, lo=0)
        p = params_for_seed(HopperParams(**fields) if params is None else params, seed)
        self.params: HopperParams = p
        self.model: mujoco.MjModel = hm.build_model(p) if model is None else model
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        self.native = native
        self.seed: int | None = seed
        self.phase0_rad: float = p.phi0_rad
        self._sensor = {}
        for i in range(self.model.nsensor):
            sn = self.model.sensor(i)
            self._sensor[sn.name] = slice(int(sn.adr[0]), int(sn.adr[0] + sn.dim[0]))
        self._bed = BedSurface.from_model(self.model)
        self._voltage_v: float | None = None
        # the integration state (time, state, controls, applied forces) the sensors were last
        # computed for: a change made outside this class (a direct mj_step, a qpos edit) is
        # noticed too; None: stale
        self._fresh_key: bytes | None = None
        self._key_buf = np.empty(mujoco.mj_stateSize(self.model, _KEY_SPEC))
        self._installed = 0  # depth of this stepper's own suction() contexts
        aero.law_of(self.model)  # read once for the stepper's life (the callback's cache)
        self.reset(seed)

    # --- running --------------------------------------------------------------------
    @property
    def timestep_s(self) -> float:
        """The model's timestep (s)."""
        return float(self.model.opt.timestep)

    def reset(self, seed: int | None = 0) -> Stepper:
        """Back to the start keyframe plus the seeded jitter (``seed=None``: none); the
        DC drive's voltage back to the params' (its control to 1). Returns self."""
        check_types({"seed": seed}, type_hints(Stepper.reset))
        if seed is not None:
            check_int("seed", seed, lo=0)
        _, self.phase0_rad = start_data(self.model, self.params, seed, self.data)
        self.seed = seed
        self._voltage_v = nominal_voltage_v(self.params) if self.params.drive == "dc" else None
        self._fresh_key = None
        return self

    def step(self, n: int = 1) -> Stepper:
        """Advance ``n`` timesteps with the suction installed (``mj_step``). Raises
        SimulationDiverged naming the time when MuJoCo warns (an instability: it may then
        have reset the state) or the state goes non-finite. Returns self."""
        check_int("n", n, lo=1, hi=MAX_STEPS_PER_CALL)
        before = self.data.warning.number.copy()
        t0 = float(self.data.time)
        if self._installed:  # inside this stepper's suction(): installed already
            mujoco.mj_step(self.model, self.data, nstep=int(n))
        else:
            with self.suction():
                mujoco.mj_step(self.model, self.data, nstep=int(n))
        self._fresh_key = None
        new = self.data.warning.number > before
        if new.any() or not (np.isfinite(self.data.qpos).all()
                             and np.isfinite(self.data.qvel).all()):
            now = self.data.warning.number
            raised = {mujoco.mjtWarning(i).name: int(now[i] - before[i])
                      for i in np.flatnonzero(new)}
            what = ", ".join(f"{k} x{v}" for k, v in raised.items()) or "a non-finite state"
            raise SimulationDiverged(
                f"the hopper went unstable between t = {t0:.6g} and {self.data.time:.6g} s "
                f"(MuJoCo: {what}) at timestep {self.timestep_s:g} s; try a smaller "
                + ("timestep_s (its bed's dashpots: model.resolved_timestep_s gives the default)"
                   if self.params.resolved_contact == "winkler"
                   else "timestep_s or a larger solref_timeconst_s"), time_s=t0)
        return self

    @contextlib.contextmanager
    def suction(self) -> Iterator[None]:
        """The context in which this model feels its suction: the callback installed (it
        stands down if the model carries the "hopper.suction" plugin). :meth:`step`
        installs it for each call; stepping many short calls inside ``with
        hopper.suction():`` installs it once."""
        with callback.installed(self.model, native=self.native):
            self._installed += 1
            try:
                yield
            finally:
                self._installed -= 1

    @property
    def state(self) -> np.ndarray:
        """The full physics state (``mjSTATE_FULLPHYSICS``: time, qpos, qvel, act, plugin
        state), a copy; assign an array of the same size to restore one."""
        out = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_getState(self.model, self.data, out, STATE_SPEC)
        return out

    @state.setter
    def state(self, value: np.ndarray) -> None:
        value = np.asarray(value, dtype=float)
        size = mujoco.mj_stateSize(self.model, STATE_SPEC)
        if value.shape != (size,):
            raise ValueError(f"state has shape {value.shape}; this model's full physics state "
                             f"is ({size},)")
        mujoco.mj_setState(self.model, self.data, value, STATE_SPEC)
        self._fresh_key = None

    # --- controls -------------------------------------------------------------------
    @property
    def ctrl(self) -> np.ndarray:
        """The actuator control (a view of ``data.ctrl``): the constant drive's commanded
        rate omega (rad/s), or the DC drive's voltage as a fraction of the params' (see
        :attr:`voltage_v`)."""
        return self.data.ctrl

    @property
    def voltage_v(self) -> float | None:
        """The DC motor's voltage (V; ``drive="dc"``), a control that may change mid-run;
        None for the constant drive. Setting it sets the control to f(V) / f, with f(V) the
        paper's free-running frequency at V (Sec. 2, 3-5.5 V) and f the params' frequency:
        torque = stall (f(V) / f - rate / omega), so the motor runs freely at f(V). The
        suction's strength stays the bed's (its omega in the law is the params')."""
        return self._voltage_v

    @voltage_v.setter
    def voltage_v(self, value: float) -> None:
        if self.params.drive != "dc":
            raise ValueError(f"voltage_v is a control of drive='dc'; this hopper has drive="
                             f"{self.params.drive!r} (the rotor held at omega; set "
                             "HopperParams(drive='dc'))")
        ratio = paper.frequency_at_voltage(value) / self.params.resolved_frequency_hz
        lo, hi = self.model.actuator_ctrlrange[0]
        if not lo <= ratio <= hi:
            raise ValueError(f"voltage_v={value!r} needs a control of {ratio:.4g}, outside the "
                             f"model's range [{lo:g}, {hi:g}] (rebuild the model)")
        self.data.ctrl[0] = ratio
        self._voltage_v = float(value)

    # --- named state ----------------------------------------------------------------
    def _sensors(self, name: str) -> np.ndarray:
        mujoco.mj_getState(self.model, self.data, self._key_buf, _KEY_SPEC)
        key = self._key_buf.tobytes()
        if key != self._fresh_key:
            with self.suction():  # the contact force depends on every force
                mujoco.mj_forward(self.model, self.data)
            self._fresh_key = key
        return self.data.sensordata[self._sensor[name]]

    @property
    def time_s(self) -> float:
        """Simulated time (s)."""
        return float(self.data.time)

    @property
    def position_m(self) -> np.ndarray:
        """Platform origin (the base box's centre), world (m), (3,)."""
        return self._sensors("platform_pos").copy()

    @property
    def quat(self) -> np.ndarray:
        """Platform orientation (w, x, y, z), world."""
        return self._sensors("platform_quat").copy()

    @property
    def velocity_m_s(self) -> np.ndarray:
        """Platform origin velocity, world (m/s), (3,)."""
        return self._sensors("platform_linvel").copy()

    @property
    def speed_m_s(self) -> float:
        """Platform velocity along +x, the direction of travel (m/s): instantaneous, so it
        swings by about A omega within each motor period; the gait's speed is its mean."""
        return float(self._sensors("platform_linvel")[0])

    @property
    def angular_velocity_rad_s(self) -> np.ndarray:
        """Platform angular velocity, world (rad/s), (3,)."""
        return self._sensors("platform_angvel").copy()

    @property
    def gap_m(self) -> float:
        """Height of the base's bottom-face centre above the bed (m; negative: pressed into
        the soft contact), along the bed's normal, as :func:`hopper_mj.simulate` records."""
        pos, quat = self._sensors("platform_pos"), self._sensors("platform_quat")
        return float(base_gap_m(self._bed, 0.5 * self.params.platform_thickness_m,
                                pos[None], quat[None])[0])

    def _attitude(self) -> tuple[float, float, float]:
        roll, pitch, yaw = attitude_rad(self._sensors("platform_quat")[None])
        return float(roll[0]), float(pitch[0]), float(yaw[0])

    @property
    def roll_rad(self) -> float:
        """Platform roll about x (rad), intrinsic z-y-x angles, world frame."""
        return self._attitude()[0]

    @property
    def pitch_rad(self) -> float:
        """Platform pitch about y (rad; positive: nose, +x, down), world frame (not the
        bed's grade)."""
        return self._attitude()[1]

    @property
    def yaw_rad(self) -> float:
        """Platform yaw about z (rad)."""
        return self._attitude()[2]

    @property
    def rotor_phase_rad(self) -> float:
        """Rotor hinge angle q (rad, unwrapped; q = omega t + phi0 with the constant drive)."""
        return float(self._sensors("rotor_phase")[0])

    @property
    def rotor_rate_rad_s(self) -> float:
        """Rotor hinge rate dq/dt (rad/s)."""
        return float(self._sensors("rotor_rate")[0])

    @property
    def led_pos_m(self) -> np.ndarray:
        """The LED site, world (m), (3,)."""
        return self._sensors("led_pos").copy()

    def _bed_force_n(self) -> np.ndarray:
        """The bed's net force on the mechanism now (N, world; zeros without a bed)."""
        self._sensors("platform_pos")  # brings sensordata up to date
        f = bed_force_rows(aero.law_of(self.model), self._sensor, self.data.sensordata[None])
        return np.zeros(3) if f is None else f[0]

    @property
    def normal_force_n(self) -> float:
        """World z of the bed's net contact force on the mechanism (N; 0 without a bed)."""
        return float(self._bed_force_n()[2])

    @property
    def in_contact(self) -> bool:
        """Whether the bed pushes on the mechanism (its contact force is nonzero)."""
        return bool(np.any(self._bed_force_n() != 0))

    def __repr__(self) -> str:
        p = self.params
        return (f"{type(self).__name__}(substrate={p.substrate!r}, "
                f"{p.resolved_frequency_hz:g} Hz, drive={p.drive!r}, t={self.time_s:.6g} s)")


def nominal_voltage_v(params: HopperParams) -> float | None:
    """The voltage of ``params``' frequency in the paper's table (Sec. 2): voltage_v, else
    (frequency_hz not given) the default 5.5 V, else the voltage whose frequency it is
    (None outside 3-5.5 V's frequencies)."""
    if params.voltage_v is not None:
        return float(params.voltage_v)
    if params.frequency_hz is None:
        from hopper_mj.physics.params import DEFAULT_VOLTAGE_V

        return DEFAULT_VOLTAGE_V
    volts = sorted(paper.FREQUENCY_AT_VOLTAGE_HZ)
    freqs = [paper.FREQUENCY_AT_VOLTAGE_HZ[v] for v in volts]
    f = params.resolved_frequency_hz
    if not freqs[0] <= f <= freqs[-1]:
        return None
    return float(np.interp(f, freqs, volts))


def rollout(steppers: Sequence[Stepper], nstep: int, pool: Any,
            datas: Sequence[mujoco.MjData]) -> tuple[np.ndarray, np.ndarray]:
    """Advance every stepper ``nstep`` steps in one ``mujoco.rollout`` call of ``pool``
    (a ``mujoco.rollout.Rollout``; its threads use ``datas``, one MjData per thread, of
    models of one size), each from its state with its control held; the suction must be
    installed (:meth:`Stepper.suction`, or :func:`hopper_mj.physics.callback.installed`
    on all the models). Returns (states, sensors), (n, nstep, nstate) and (n, nstep,
    nsensordata): the state after each step, and the sensors MuJoCo evaluated in each step
    (for the state at its start). Each stepper ends at its last state."""
    states, sensors = pool.rollout([s.model for s in steppers], list(datas),
                                   np.stack([s.state for s in steppers]),
                                   np.stack([s.data.ctrl for s in steppers])[:, None, :],
                                   nstep=nstep)
    for s, st in zip(steppers, states, strict=True):
        if np.all(np.isfinite(st[-1])):
            s.state = st[-1]
        s._fresh_key = None
    return states, sensors


def steps_for(duration_s: float, timestep_s: float) -> int:
    """The whole number of timesteps covering ``duration_s`` (rounded up, after rounding
    away the last 6 digits' floating-point noise)."""
    return math.ceil(round(duration_s / timestep_s, 6))


__all__ = ["Stepper", "rollout", "start_data", "base_gap_m", "nominal_voltage_v"]
