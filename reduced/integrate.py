"""The reduced model's two integrators (Sec. 4): the paper's scheme and an event-based reference.

Equations (dimensionless, Sec. 4):

    z'' = -1/Gamma + cos(tau + phi0) - alpha_z z' c(z)      Eqs. (ddotz), (az) / (z3)
    x'' =  sin(tau + phi0) - alpha_x x' c(z)                 Eqs. (x), (ax)

with c the cutoff law of :func:`reduced.params.suction_cutoff`, and at z = 0 with z' < 0 the
plastic impact z' -> 0 plus the friction rule Eq. (du) (:func:`impact_friction`).

``method="paper"`` is the paper's first-order finite-difference scheme (d tau = 0.01), written
once, vectorised over any number of parameter points (:func:`paper_kernel`, the numpy
reference, and its compiled twin in :mod:`reduced.ckernel`, used by default), so that a single
run and a sweep execute the same arithmetic. ``method="events"`` locates touchdowns as roots
of z(tau) = 0, holds z = 0 in contact with continuous Coulomb friction (normal force from the
compressive acceleration, the continuum limit of Eq. du) and lifts off when the net vertical
acceleration turns positive, cos(tau + phi0) = 1/Gamma.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from reduced import ckernel as _ckernel
from reduced import metrics as _metrics
from reduced.params import ReducedParams, _cutoff_into, cutoff_scale
from reduced.validate import check_choice, check_real

METHODS: tuple[str, ...] = ("paper", "events")
POSITION_UPDATES: tuple[str, ...] = ("new", "old")
"""How the paper scheme moves positions: "new" = with the updated velocity (semi-implicit
Euler, the default), "old" = with the velocity at the start of the step (explicit Euler)."""
DTAU_PAPER = 0.01
"""The paper's time step (Sec. 4)."""
EVENTS_RTOL = 1e-10
EVENTS_ATOL = 1e-12
ZENO_FLIGHT_TAU = 1e-9
"""Flights shorter than this (tau) are treated as contact: guards against chattering."""


def impact_friction(vx0: np.ndarray | float, vz0: np.ndarray | float, mu_s: np.ndarray | float
                    ) -> np.ndarray:
    """Horizontal velocity after a plastic impact with pre-impact velocity (vx0, vz0), Eq. (du).

    vx = vx0 - sign(vx0) mu_s |vz0| if |vx0| > mu_s |vz0|, else 0, computed as
    vx0 - clip(vx0, -m, m) with m = mu_s |vz0|, which is the same number in floating point
    (and the form the vectorised kernel uses).
    """
    vx0 = np.asarray(vx0, dtype=float)
    m = np.asarray(mu_s) * np.abs(np.asarray(vz0, dtype=float))
    return vx0 - np.maximum(np.minimum(vx0, m), -m)


@dataclass(frozen=True)
class Trajectory:
    """One run of the reduced model, sampled every ``dtau`` (dimensionless, Sec. 4).

    tau (omega t), x and z (A), vx and vz (A omega), in_contact (bool) are arrays of equal
    length; touchdowns and takeoffs hold the tau of each landing and lift-off.
    """

    params: ReducedParams
    method: str
    dtau: float
    position_update: str | None
    tau: np.ndarray
    x: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vz: np.ndarray
    in_contact: np.ndarray
    touchdowns: np.ndarray
    takeoffs: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)

    def metrics(self, **options: Any) -> dict[str, float | int]:
        """:func:`reduced.metrics.trajectory_metrics` of this run."""
        return _metrics.of_trajectory(self, **options)

    def mean_speed(self, transient_tau: float = _metrics.TRANSIENT_TAU) -> float:
        return float(_metrics.mean_speed_fit(self.tau, self.x, transient_tau))


# --- the paper's scheme, vectorised ---------------------------------------------------------
@dataclass(frozen=True)
class Batch:
    """Parameter arrays (shape (N,)) of N points sharing one cutoff law."""

    gamma: np.ndarray
    alpha_z: np.ndarray
    alpha_x: np.ndarray
    h_m: np.ndarray
    mu_s: np.ndarray
    phi0: np.ndarray
    z0: np.ndarray
    vx0: np.ndarray
    vz0: np.ndarray
    cutoff: str

    @classmethod
    def of(cls, points: list[ReducedParams]) -> Batch:
        laws = {p.cutoff for p in points}
        if len(laws) != 1:
            raise ValueError(f"cutoff={sorted(laws)!r}: a batch needs one cutoff law")
        cols = {n: np.array([getattr(p, n) for p in points], dtype=float)
                for n in ("gamma", "alpha_z", "alpha_x", "h_m", "mu_s", "phi0", "z0", "vx0",
                          "vz0")}
        return cls(cutoff=laws.pop(), **cols)

    def __len__(self) -> int:
        return self.gamma.size


class Recorder(Protocol):
    def start(self, x: np.ndarray, z: np.ndarray, vx: np.ndarray, vz: np.ndarray,
              contact: np.ndarray) -> None: ...

    def record(self, n: int, x: np.ndarray, z: np.ndarray, vx: np.ndarray, vz: np.ndarray,
               contact: np.ndarray) -> None: ...


def n_steps_for(periods: float, dtau: float) -> int:
    """Number of steps of size dtau covering ``periods`` motor periods (2 pi each)."""
    return int(math.ceil(periods * 2.0 * math.pi / dtau - 1e-9))


def tau_grid(n_steps: int, dtau: float) -> np.ndarray:
    """The sample times tau_n = n dtau, n = 0..n_steps (the same array for every caller)."""
    return np.arange(n_steps + 1, dtype=float) * dtau


def drive_table(tau: np.ndarray, phi0: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """cos(tau + phi0) and sin(tau + phi0) per step, shape (T,) if phi0 is shared, else (T, N)."""
    shared = bool(np.all(phi0 == phi0[0]))
    arg = tau + phi0[0] if shared else tau[:, None] + phi0[None, :]
    return np.cos(arg), np.sin(arg), shared


def paper_kernel(batch: Batch, n_steps: int, dtau: float, position_update: str,
                 recorder: Recorder) -> None:
    """The paper's first-order finite-difference scheme, d tau steps, for N points at once.

    Each step, from the state at tau_n: accelerations of Eqs. (ddotz), (az)/(z3), (x), (ax);
    velocities v += dtau a; positions r += dtau v, with the new velocity ("new",
    semi-implicit Euler) or the old one ("old", explicit Euler). Then the bed: where z <= 0
    set z = 0 and, if z' < 0, apply the plastic impact z' -> 0 and Eq. (du) to x' with the
    pre-impact (just updated) velocities. A resting platform thus gets each step the friction
    impulse mu_s dtau |a_z|: Coulomb friction with the normal force of the compressive
    acceleration. The contact flag is z = 0 with z' <= 0. ``recorder`` sees every state.
    """
    check_choice("position_update", position_update, POSITION_UPDATES)
    tau = tau_grid(n_steps, dtau)
    cos_t, sin_t, _ = drive_table(tau, batch.phi0)
    g = -1.0 / batch.gamma
    az_c, ax_c, mu = batch.alpha_z, batch.alpha_x, batch.mu_s
    scale = cutoff_scale(batch.h_m, batch.cutoff)
    x = np.zeros(len(batch))
    z, vx, vz = batch.z0.copy(), batch.vx0.copy(), batch.vz0.copy()
    c, a, b, q = (np.empty_like(z) for _ in range(4))
    hit = np.empty(z.shape, bool)
    contact = (z <= 0.0) & (vz <= 0.0)
    recorder.start(x, z, vx, vz, contact)
    new = position_update == "new"
    for n in range(n_steps):
        _cutoff_into(z, scale, batch.cutoff, c)
        # a = -1/Gamma + cos - alpha_z vz c ; b = sin - alpha_x vx c (Eqs. ddotz, az, x, ax)
        np.multiply(vz, c, out=a)
        a *= az_c
        np.subtract(g, a, out=a)
        a += cos_t[n]
        np.multiply(vx, c, out=b)
        b *= ax_c
        np.subtract(sin_t[n], b, out=b)
        if new:  # v += dtau a, then r += dtau v (semi-implicit Euler)
            a *= dtau
            vz += a
            b *= dtau
            vx += b
            np.multiply(vz, dtau, out=a)
            z += a
            np.multiply(vx, dtau, out=b)
            x += b
        else:  # r += dtau v, then v += dtau a (explicit Euler)
            np.multiply(vz, dtau, out=c)
            z += c
            np.multiply(vx, dtau, out=c)
            x += c
            a *= dtau
            vz += a
            b *= dtau
            vx += b
        # the bed: z <= 0 -> z = 0; the impact speed |vz| (where z' < 0) is removed from vz
        # (-> 0) and Eq. (du) applied: vx -= clip(vx, -mu |vz|, mu |vz|), i.e.
        # vx - sign(vx) mu |vz| if |vx| > mu |vz| else 0, exactly.
        np.less_equal(z, 0.0, out=hit)
        np.maximum(z, 0.0, out=z)
        np.minimum(vz, 0.0, out=q)
        q *= hit  # q = -(impact speed) where z' < 0 at the bed, else 0
        vz -= q
        q *= mu
        np.maximum(vx, q, out=a)
        np.negative(q, out=q)
        np.minimum(a, q, out=a)
        vx -= a
        contact = hit & (vz <= 0.0)
        recorder.record(n + 1, x, z, vx, vz, contact)


class FullRecorder:
    """Stores every state of a batch (use for one or a few points)."""

    def __init__(self, n_points: int, n_steps: int):
        shape = (n_points, n_steps + 1)
        self.x, self.z, self.vx, self.vz = (np.empty(shape) for _ in range(4))
        self.contact = np.empty(shape, bool)

    def start(self, x, z, vx, vz, contact) -> None:  # noqa: ANN001
        self.record(0, x, z, vx, vz, contact)

    def record(self, n, x, z, vx, vz, contact) -> None:  # noqa: ANN001
        self.x[:, n], self.z[:, n], self.vx[:, n], self.vz[:, n] = x, z, vx, vz
        self.contact[:, n] = contact


def events_from_contact(tau: np.ndarray, contact: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(takeoffs, touchdowns): tau of the first flight / first contact sample of each phase."""
    prev, cur = contact[:-1], contact[1:]
    return tau[1:][prev & ~cur], tau[1:][~prev & cur]


def _simulate_paper(p: ReducedParams, periods: float, dtau: float, position_update: str,
                    backend: str = "auto") -> Trajectory:
    check_choice("position_update", position_update, POSITION_UPDATES)
    n = n_steps_for(periods, dtau)
    if _ckernel.resolve_backend(backend) == "c":
        rec = _ckernel.run(Batch.of([p]), n, dtau, position_update, trajectory=True,
                           threads=1)
        rec.contact = rec.contact.astype(bool)
    else:
        rec = FullRecorder(1, n)
        paper_kernel(Batch.of([p]), n, dtau, position_update, rec)
    tau = tau_grid(n, dtau)
    takeoffs, touchdowns = events_from_contact(tau, rec.contact[0])
    return Trajectory(p, "paper", dtau, position_update, tau, rec.x[0], rec.z[0], rec.vx[0],
                      rec.vz[0], rec.contact[0], touchdowns, takeoffs)


# --- the event-based reference integrator ---------------------------------------------------
def _next_liftoff(t: float, p: ReducedParams) -> float:
    """First tau >= t with cos(tau + phi0) = 1/Gamma, cos increasing; inf if Gamma <= 1.

    Nudged up by ulps until the net vertical acceleration is >= 0 (no spurious re-landing).
    """
    theta_l = p.liftoff_phase_rad
    if math.isnan(theta_l):
        return math.inf
    k = math.ceil((t + p.phi0 - theta_l) / (2.0 * math.pi) - 1e-12)
    tl = max(theta_l + 2.0 * math.pi * k - p.phi0, t)
    for _ in range(64):
        if math.cos(tl + p.phi0) - 1.0 / p.gamma >= 0.0:
            break
        tl = math.nextafter(tl, math.inf)
    return tl


class _Segment:
    """A piece of the trajectory on [t0, t1] with an evaluator of (x, z, vx, vz)."""

    def __init__(self, t0: float, t1: float, fn: Callable[[np.ndarray], np.ndarray]):
        self.t0, self.t1, self.fn = t0, t1, fn


def _simulate_events(p: ReducedParams, periods: float, dtau: float, rtol: float, atol: float
                     ) -> Trajectory:
    n = n_steps_for(periods, dtau)
    tau = tau_grid(n, dtau)
    t_end = float(tau[-1])
    scale, ginv, ph = cutoff_scale(p.h_m, p.cutoff), 1.0 / p.gamma, p.phi0
    buf = np.empty(())

    def cut(zz: float) -> float:
        return float(_cutoff_into(np.asarray(max(zz, 0.0)), scale, p.cutoff, buf))

    def flight_rhs(t: float, y: np.ndarray) -> list[float]:
        c = cut(y[1])
        return [y[2], y[3], math.sin(t + ph) - p.alpha_x * y[2] * c,
                -ginv + math.cos(t + ph) - p.alpha_z * y[3] * c]

    def landing(t: float, y: np.ndarray) -> float:
        return y[1]

    landing.terminal, landing.direction = True, -1.0  # type: ignore[attr-defined]

    def normal(t: float) -> float:  # compressive acceleration while resting (z' = 0)
        return ginv - math.cos(t + ph)

    def stick_margin(t: float) -> float:  # > 0: static friction cannot hold
        return abs(math.sin(t + ph)) - p.mu_s * normal(t)

    segments: list[_Segment] = []
    touchdowns: list[float] = []
    takeoffs: list[float] = []
    info = {"zeno_switches": 0, "segments": 0}
    t, x, z, vx, vz = 0.0, 0.0, p.z0, p.vx0, p.vz0
    airborne = z > 0.0 or vz > 0.0
    if not airborne and vz < 0.0:  # starts by landing
        vx, vz = float(impact_friction(vx, vz, p.mu_s)), 0.0
        touchdowns.append(0.0)

    while t < t_end:
        info["segments"] += 1
        if airborne:
            sol = solve_ivp(flight_rhs, (t, t_end), [x, z, vx, vz], method="DOP853",
                            rtol=rtol, atol=atol, events=landing, dense_output=True)
            t1 = float(sol.t[-1])
            segments.append(_Segment(t, t1, sol.sol))
            if sol.status != 1:  # reached the end
                break
            x, _, vx_pre, vz_pre = (float(v) for v in sol.y_events[0][0])
            if t1 - t < ZENO_FLIGHT_TAU and takeoffs and takeoffs[-1] == t:
                takeoffs.pop()  # chattering: the relaunch never got off; keep contact
                info["zeno_switches"] += 1
            else:
                touchdowns.append(t1)
            t, z, vz = t1, 0.0, 0.0
            vx = float(impact_friction(vx_pre, vz_pre, p.mu_s))  # Eq. (du)
            airborne = False
            continue
        # in contact: z = 0 until the net vertical acceleration turns positive
        if math.cos(t + ph) - ginv > 0.0:
            takeoffs.append(t)
            airborne = True
            continue
        t_lift = min(_next_liftoff(t, p), t_end)
        t, x, vx = _contact_phase(p, t, t_lift, x, vx, segments, stick_margin, normal)
        if t_lift < t_end:
            takeoffs.append(t_lift)
            airborne = True
        t = t_lift

    samples = np.empty((4, tau.size))
    j = 0
    for k, seg in enumerate(segments):
        last = k == len(segments) - 1
        hi = np.searchsorted(tau, seg.t1, side="right" if last else "left")
        if hi > j:
            samples[:, j:hi] = np.asarray(seg.fn(tau[j:hi])).reshape(4, -1)
        j = hi
    samples[1] = np.maximum(samples[1], 0.0)
    td, to = np.array(touchdowns), np.array(takeoffs)
    contact = _metrics.contact_from_events(tau, samples[1], to, td)
    return Trajectory(p, "events", dtau, None, tau, samples[0], samples[1], samples[2],
                      samples[3], contact, td, to, info)


def _contact_phase(p: ReducedParams, t: float, t_lift: float, x: float, vx: float,
                   segments: list[_Segment], stick_margin: Callable[[float], float],
                   normal: Callable[[float], float]) -> tuple[float, float, float]:
    """Resting on the bed from t to t_lift: Coulomb friction mu_s N, N = 1/Gamma - cos.

    Sliding: x'' = sin(tau + phi0) - alpha_x x' - sign(x') mu_s N (c(0) = 1); the slide ends
    when x' reaches 0. Sticking (x' = 0) holds while |sin(tau + phi0)| <= mu_s N, the static
    limit, and releases in the direction of the drive. Returns (t_lift, x, vx).
    """
    ph = p.phi0
    while t < t_lift:
        if vx == 0.0:
            if stick_margin(t) > 0.0:
                vx = 0.0
                s = math.copysign(1.0, math.sin(t + ph))
            else:
                t1 = _first_rise(stick_margin, t, t_lift)
                segments.append(_Segment(t, t1, _constant(x)))
                t = t1
                if t >= t_lift:
                    break
                s = math.copysign(1.0, math.sin(t + ph))
        else:
            s = math.copysign(1.0, vx)

        def slide_rhs(tt: float, y: np.ndarray, s: float = s) -> list[float]:
            return [y[1], math.sin(tt + ph) - p.alpha_x * y[1] - s * p.mu_s * normal(tt)]

        def stops(tt: float, y: np.ndarray) -> float:
            return y[1]

        # the slide ends when x' comes back to 0 (from rest, x' = 0 at t is not a crossing)
        stops.terminal, stops.direction = True, -s  # type: ignore[attr-defined]
        y0 = [x, vx]
        sol = solve_ivp(slide_rhs, (t, t_lift), y0, method="DOP853", rtol=EVENTS_RTOL,
                        atol=EVENTS_ATOL, events=stops, dense_output=True)
        t1 = float(sol.t[-1])
        segments.append(_Segment(t, t1, _slide_eval(sol.sol)))
        x = float(sol.y[0, -1])
        vx = 0.0 if sol.status == 1 else float(sol.y[1, -1])
        if sol.status == 1:
            x = float(sol.y_events[0][0][0])
        t = t1
    return t_lift, x, vx


def _first_rise(f: Callable[[float], float], t0: float, t1: float, step: float = 0.01
                ) -> float:
    """First t in (t0, t1] where f turns positive (scan then bracket with brentq), else t1."""
    a = t0
    fa = f(a)
    while a < t1:
        b = min(a + step, t1)
        fb = f(b)
        if fb > 0.0:
            if fa >= 0.0:
                return a
            r = brentq(f, a, b, xtol=1e-14, rtol=4 * np.finfo(float).eps)
            return math.nextafter(r, math.inf) if f(r) <= 0.0 else r
        a, fa = b, fb
    return t1


def _constant(x: float) -> Callable[[np.ndarray], np.ndarray]:
    def fn(tt: np.ndarray) -> np.ndarray:
        tt = np.atleast_1d(tt)
        return np.stack([np.full(tt.shape, x), np.zeros(tt.shape), np.zeros(tt.shape),
                         np.zeros(tt.shape)])
    return fn


def _slide_eval(sol: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
    def fn(tt: np.ndarray) -> np.ndarray:
        y = np.asarray(sol(np.atleast_1d(tt))).reshape(2, -1)
        zero = np.zeros(y.shape[1])
        return np.stack([y[0], zero, y[1], zero])
    return fn


# --- the public entry point ------------------------------------------------------------------
def simulate(params: ReducedParams | None = None, periods: float = 25.0,
             dtau: float = DTAU_PAPER, method: str = "paper", *,
             position_update: str = "new", rtol: float = EVENTS_RTOL,
             atol: float = EVENTS_ATOL, backend: str = "auto") -> Trajectory:
    """Integrate the reduced model (Sec. 4) for ``periods`` motor periods from x = 0.

    method="paper": the paper's first-order scheme with step ``dtau`` (default 0.01) and
    the contact rule Eq. (du); ``position_update`` "new" (semi-implicit, default) or "old"
    (explicit Euler); ``backend`` "auto" (the compiled kernel if it builds, else numpy with
    a one-time warning), "c" or "numpy" (:mod:`reduced.ckernel`; same results to rounding).
    method="events": the event-located reference integrator (DOP853 with ``rtol``/``atol``
    in flight); ``dtau`` is then only the output sampling step.
    """
    p = ReducedParams() if params is None else params
    if not isinstance(p, ReducedParams):
        raise ValueError(f"params={params!r} is not a ReducedParams")
    check_choice("method", method, METHODS)
    check_real("periods", periods, lo=0.0, lo_open=True)
    check_real("dtau", dtau, lo=0.0, hi=1.0, lo_open=True)
    if method == "paper":
        return _simulate_paper(p, periods, dtau, position_update, backend)
    check_real("rtol", rtol, lo=0.0, lo_open=True)
    check_real("atol", atol, lo=0.0, lo_open=True)
    return _simulate_events(p, periods, dtau, rtol, atol)


def mean_speed(trajectory: Trajectory, transient_tau: float = _metrics.TRANSIENT_TAU) -> float:
    """The paper's mean speed (A omega): slope of the linear fit of x(tau) for tau > 10."""
    return float(_metrics.mean_speed_fit(trajectory.tau, trajectory.x, transient_tau))
