"""benchmarks/bed_share_trial.py: the porous half-space's Dirichlet-to-Neumann problem under
the base, against the disc's closed forms and the local limit."""

from __future__ import annotations

import math

import pytest


@pytest.fixture(scope="module")
def trial(load_benchmark):
    return load_benchmark("bed_share_trial")


def test_incompressible_disc_gives_its_closed_forms(trial):
    """F = (4/3) R^3 (mu / kappa) v and the tilt share 8/15 (Dyda 2012; tilt_film_trial's
    docstring), on a 32-cell grid: F within 3 % (the staircase edge), the share within 1 %."""
    f, t, s2 = trial.impedances("disc", 0.0, cells=32)
    radius = 1.0 / math.sqrt(math.pi)
    assert f.real == pytest.approx(4.0 / 3.0 * radius**3, rel=3e-2)
    assert abs(f.imag) < 1e-8 * abs(f)
    assert (t / (f * s2)).real == pytest.approx(8.0 / 15.0, rel=1e-2)
    assert s2 == pytest.approx(radius**2 / 4.0, rel=2e-2)  # a disc's int x^2 / area


def test_a_fast_compressible_bed_is_the_local_law(trial):
    """When omega L^2 / D is large the pressure stays within a skin far thinner than the
    base, each cell's inflow follows its own pressure, and the tilt share against the heave
    at that frequency tends to the local law's 1; the static share stays below."""
    f, t, s2 = trial.impedances("square", 1e5, cells=32)
    assert t.real / (f.real * s2) == pytest.approx(1.0, abs=0.03)
    f0, t0, s20 = trial.impedances("square", 0.0, cells=32)
    assert (t0 / (f0 * s20)).real < 0.6


def test_compressibility_weakens_heave_more_than_tilt(trial):
    """At poppy seeds' 5.5 V frequency the heave loses more of its damping than the tilt:
    the gas reaches ~2 cm deep, the heave's pressure field deeper than the tilt's."""
    k = trial.bed_factors("poppy", 5.5)
    assert 1.0 < k["omega_l2_over_d"] < 50.0
    assert 0.5 < k["heave"] < k["tilt"] < 1.0
    assert k["share_dynamic"] > k["share_static"]


def test_bad_shape_is_refused_in_one_line(trial):
    with pytest.raises(ValueError, match="shape") as err:
        trial.impedances("triangle", 0.0)
    assert "\n" not in str(err.value)


def test_the_placements_are_the_scorecards_o9_designs(trial):
    """--placements runs the scorecard's O9 motor placements (and 10 mm back), no others."""
    from hopper_mj.experiments.validation import _run_specs

    specs = _run_specs()
    o9 = [{key: v for key, v in specs[name].items() if key.startswith("motor_")}
          for name in ("motor_high", "motor_offset", "motor_offset_across")]
    placed = [overrides for _, overrides in trial.PLACEMENTS]
    assert placed[0] == {}
    assert [placed[1], placed[2], placed[4]] == o9
    assert placed[3] == {"motor_offset_m": (-o9[1]["motor_offset_m"][0], 0.0)}


def test_the_placements_table_names_the_fastest_placement_per_seed(trial):
    gait = {"period1_periods": 10, "period1_max_apex_a": 1.0, "period2_periods": 0,
            "hops_per_period": 1.0, "tilt_deg": 0.5}
    speeds = {0: (30.0, 10.0, 20.0), 1: (-5.0, 12.0, 2.0), 3: (1.0, 1.0, 40.0)}
    rows = [{**gait, "speed_cm_s": speeds.get(i, (0.0, 0.0, 0.0))[s]}
            for i in range(len(trial.PLACEMENTS)) for s in range(len(trial.SEEDS))]
    text = trial.placements_markdown(rows, {"heave": 0.845, "share_dynamic": 0.616}, 2.0, "cmd")
    labels = [label for label, _ in trial.PLACEMENTS]
    assert (f"seed 0: {labels[0]} (30.0 cm/s); seed 1: {labels[1]} (12.0 cm/s); "
            f"seed 2: {labels[3]} (40.0 cm/s).") in text
    assert text.count("\n| ") == len(trial.PLACEMENTS) + 1  # header and one row each
