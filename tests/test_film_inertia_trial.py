"""benchmarks/air_inertia_trial.py's FilmInertia (benchmarks/film_inertia_trial.py): the film
path's air with its inertia, against the parallel paths' closed-form impedance."""

from __future__ import annotations

import numpy as np
import pytest

import hopper_mj
from hopper_mj.physics import aero
from hopper_mj.physics.params import LOCAL_LAW_MODEL, HopperParams


def pitch_response(trial, gap_a: float, beta=(8 / 15, 0.33), periods: int = 6,
                   steps_per_period: int = 4000):
    """Drive the pitch rate as cos(omega t) at a fixed gap (no heave) and return (the
    correction torque's complex amplitude over the last two periods, the film, omega)."""
    p = HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW_MODEL)
    hop = hopper_mj.Hopper(p, seed=None)
    m, d = hop.model, hop.data
    film = trial.FilmInertia(p, aero.law_of(m), beta, trial.square_integrals())
    omega = p.omega_rad_s
    dt = 2 * np.pi / omega / steps_per_period
    m.opt.timestep = dt
    t = np.arange(periods * steps_per_period) * dt
    torque = np.empty_like(t)
    d.qvel[:] = 0.0
    for i, ti in enumerate(t):
        d.qvel[trial.DOF_PITCH] = np.cos(omega * ti)
        d.qfrc_applied[:] = 0.0
        film.apply(m, d, gap_a * p.amplitude_m)
        torque[i] = d.qfrc_applied[trial.DOF_PITCH]
    late = t >= t[-1] - 2 * 2 * np.pi / omega
    basis = np.stack([np.cos(omega * t[late]), np.sin(omega * t[late])], axis=1)
    (c, s), *_ = np.linalg.lstsq(basis, torque[late], rcond=None)
    return c - 1j * s, film, omega  # torque = Re[amplitude e^{i omega t}]


@pytest.mark.parametrize("gap_a", [0.5, 1.0, 2.0])
def test_correction_is_the_parallel_paths_impedance_less_the_laws(load_benchmark, gap_a):
    """At a fixed gap the air's torque is -Z w with Z = 1 / (1/R_b + 1/(R_f + i omega I_f))
    (the bed's resistance in parallel with the film's resistance and inertia); the law
    gives -R_b R_f / (R_b + R_f) w, and the trial adds the difference."""
    trial = load_benchmark("air_inertia_trial")
    amp, film, omega = pitch_response(trial, gap_a)
    g = gap_a * film.amplitude_m
    r_b, r_f = film.r_bed[2], film.r_film_at_a[2] / gap_a**3
    inertia = film.inertance_m[2] / g
    z = 1.0 / (1.0 / r_b + 1.0 / (r_f + 1j * omega * inertia))
    expected = -(z - r_b * r_f / (r_b + r_f))
    assert abs(expected) > 0.02 * r_b * r_f / (r_b + r_f)  # the inertia is felt here
    assert amp == pytest.approx(expected, rel=2e-3)


def test_a_thin_film_hides_its_inertia_so_no_floor_is_needed(load_benchmark):
    """At 0.02 A the film's resistance (~g^-3) outgrows its inertia (~g^-1): the correction
    is below 1e-3 of the law's torque, though the film's inertia alone is five times the
    mechanism's pitch inertia there."""
    trial = load_benchmark("air_inertia_trial")
    amp, film, _ = pitch_response(trial, 0.02)
    r_b, r_f = film.r_bed[2], film.r_film_at_a[2] / 0.02**3
    assert abs(amp) < 1e-3 * r_b * r_f / (r_b + r_f)
    hop = hopper_mj.Hopper(HopperParams(substrate="poppy", voltage_v=5.5, **LOCAL_LAW_MODEL),
                           seed=None)
    pitch_inertia = load_benchmark("film_inertia_trial").pitch_inertia_kg_m2(hop)
    assert film.inertance_m[2] / (0.02 * film.amplitude_m) > 5 * pitch_inertia


def test_bad_substrate_is_refused_in_one_line(load_benchmark):
    trial = load_benchmark("air_inertia_trial")
    p = HopperParams(substrate="glass", voltage_v=5.5)
    law = aero.law_of(hopper_mj.Hopper(p, seed=None).model)
    with pytest.raises(ValueError, match="substrate='glass'") as err:
        trial.FilmInertia(p, law, 1.0, trial.square_integrals())
    assert "\n" not in str(err.value)
