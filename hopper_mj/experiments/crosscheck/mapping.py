"""The mapping between the 2D model's dimensionless point and the planar MuJoCo model (both ways).

:func:`hopper_params_for` turns a :class:`reduced.ReducedParams` (Gamma, alpha_z, alpha_x,
h_m, mu_s, phi0, cutoff, z0) into the :class:`HopperParams` of the planar model;
:func:`reduced_params_for` is the inverse. The mechanism keeps its own mass M, amplitude A
and frequency f (5.5 V, 285 Hz) and gravity is set to g = A omega^2 / Gamma, so the
timestep, the contact time constant and the penetration in A are the same fractions of a
motor period and of A at every Gamma (keeping g and choosing f would mix contact
resolution into the Gamma dependence). Initial conditions correspond: base height z0 A,
hinge angle q = tau + phi0 at tau = 0, and the platform velocity (vx0, vz0) A omega written
into the start keyframe (:func:`planar_model`).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import mujoco
import numpy as np

from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams
from reduced import ReducedParams

TWO_PI = 2.0 * math.pi
MECHANISM_FREQUENCY_HZ = 285.0
"""f of every cross-check run: the paper's 5.5 V motor (Sec. 2); A and M are the defaults."""
MAPPED_FIELDS = ("gravity_m_s2", "alpha_z", "alpha_x", "h_m", "cutoff", "mu", "phi0_rad",
                 "initial_gap_m")
"""HopperParams fields set by the mapping (overrides may not name them)."""


def _wrap_phase(phi: float) -> float:
    """phi0 in [0, 2 pi) (the forcing only sees it mod 2 pi; HopperParams wants |phi0| <= 4 pi)."""
    return float(np.mod(phi, TWO_PI))


def hopper_params_for(params: ReducedParams, **overrides: Any) -> HopperParams:
    """The planar MuJoCo parameters that realise the dimensionless point ``params``.

    Keeps the mechanism's M, A (``amplitude_m``) and f (:data:`MECHANISM_FREQUENCY_HZ`,
    unless overridden) and sets gravity_m_s2 = A omega^2 / Gamma; alpha_z, alpha_x, h_m,
    cutoff, mu = mu_s and phi0 carry over unchanged (they are already dimensionless or
    per A); initial_gap_m = z0 A; the suction is the local law, the 2D model's Eq. (z3).
    ``overrides`` are other HopperParams fields (e.g.
    ``joint="free"``, ``timestep_s``); the mapped fields (:data:`MAPPED_FIELDS`) cannot be
    overridden. The initial velocities (vx0, vz0) are not HopperParams fields: use
    :func:`planar_model` (or :func:`run_mujoco_point`) to start from them.
    """
    if not isinstance(params, ReducedParams):
        raise ValueError(f"params={params!r} is not a reduced.ReducedParams")
    bad = sorted(set(overrides) & set(MAPPED_FIELDS))
    if bad:
        raise ValueError(f"override(s) {', '.join(bad)} are set by the mapping from "
                         f"ReducedParams; change the ReducedParams instead")
    unknown = sorted(set(overrides) - {f.name for f in dataclasses.fields(HopperParams)})
    if unknown:
        raise ValueError(f"unknown HopperParams field(s) {', '.join(unknown)}")
    # the 2D model's own law, Eq. (z3) patch by patch (the field's heave at a uniform gap is
    # up to 4 % below it: hopper_mj.physics.pressure_field); suction_model="field" overrides
    base: dict[str, Any] = {"joint": "planar", "drive": "constant", "aero": True,
                            "suction_model": "local"}
    if "voltage_v" not in overrides:
        base["frequency_hz"] = MECHANISM_FREQUENCY_HZ
    base.update(overrides)
    mech = HopperParams(**base)  # A, f (and their validation) before gravity
    g = mech.amplitude_m * mech.omega_rad_s**2 / params.gamma
    return dataclasses.replace(
        mech, gravity_m_s2=g, alpha_z=params.alpha_z, alpha_x=params.alpha_x, h_m=params.h_m,
        cutoff=params.cutoff, mu=params.mu_s, phi0_rad=_wrap_phase(params.phi0),
        initial_gap_m=params.z0 * mech.amplitude_m,
    )


def reduced_params_for(params: HopperParams) -> ReducedParams:
    """The dimensionless point of a MuJoCo parameter set (inverse of :func:`hopper_params_for`).

    Gamma = A omega^2 / g (Eq. Froude), alpha_z (resolved from the substrate if None),
    alpha_x, h_m, cutoff, mu_s = mu, phi0, z0 = initial_gap_m / A, and the velocities of
    the MuJoCo start (the free-space recoil orbit, centre of mass at rest):
    vx0 = -cos phi0, vz0 = sin phi0. Geometry, masses, contact stiffness and the joint type
    have no counterpart in the reduced model and are dropped.
    """
    if not isinstance(params, HopperParams):
        raise ValueError(f"params={params!r} is not a HopperParams")
    if params.gravity_m_s2 == 0:
        raise ValueError("gravity_m_s2=0 gives Gamma = inf; the reduced model needs "
                         "gravity_m_s2 in (0, 1e3]")
    return ReducedParams(
        gamma=params.gamma, alpha_z=params.resolved_alpha_z, alpha_x=params.alpha_x,
        h_m=params.resolved_h_m, mu_s=params.mu, phi0=params.phi0_rad, cutoff=params.cutoff,
        z0=params.initial_gap_m / params.amplitude_m,
        vx0=-math.cos(params.phi0_rad), vz0=math.sin(params.phi0_rad),
    )


def planar_model(params: ReducedParams, **overrides: Any) -> tuple[HopperParams, mujoco.MjModel]:
    """(HopperParams, compiled model) of ``params`` whose start keyframe has the platform
    velocity (vx0, vz0) A omega of the reduced model's initial condition.

    Works for ``joint="planar"`` (slides x, z) and ``"free"`` (its linear velocity; the
    keyframe's angular velocity, which cancels the free-space rocking, is kept).
    """
    hp = hopper_params_for(params, **overrides)
    m = hm.build_model(hp)
    k = m.key(hm.KEYFRAME).id
    aw = hp.amplitude_m * hp.omega_rad_s
    ix, iz = (0, 1) if hp.joint == "planar" else (0, 2)
    m.key_qvel[k, ix] = params.vx0 * aw
    m.key_qvel[k, iz] = params.vz0 * aw
    return hp, m
