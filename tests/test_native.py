"""The native (C) suction callback against the Python reference, and threaded batches."""

from __future__ import annotations

import ctypes
import subprocess
import sys
import textwrap

import mujoco
import numpy as np
import pytest

import hopper_mj
from hopper_mj.engine.batch import simulate_many
from hopper_mj.engine.runner import run
from hopper_mj.errors import NativeCallbackUnavailable
from hopper_mj.physics import aero, callback, native
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams


def _relative_difference(a, b) -> float:
    """Max over the recorded arrays of |a - b| relative to that array's largest value."""
    worst = 0.0
    for name in ("pos_m", "quat", "vel_m_s", "ang_vel_rad_s", "rotor_phase_rad", "gap_m"):
        x, y = getattr(a, name), getattr(b, name)
        scale = np.abs(y).max()
        if scale > 0:
            worst = max(worst, float(np.abs(x - y).max() / scale))
    return worst


@pytest.mark.parametrize("kw", [dict(joint="planar"),
                                dict(joint="planar", substrate="millet", voltage_v=3.0,
                                     cutoff="cubic")])
def test_native_trajectory_equals_python_reference(kw):
    """Same law, rounding-level differences (summation order): within 1e-12 relative over
    3000 steps (~17 motor periods with landings)."""
    p = HopperParams(**kw)
    a = run(p, duration_s=0.06, seed=0, native=True)
    b = run(p, duration_s=0.06, seed=0, native=False)
    assert abs(a.stats["n_steps"] - 0.06 / hm.resolved_timestep_s(p)) <= a.stats["steps_per_sample"]
    assert 0 < _relative_difference(a, b) < 1e-12  # not the same code path, same law


@pytest.mark.slow  # the pressure field made it long for the default suite
def test_free_joint_native_differs_from_python_only_by_rounding_noise():
    """The rocking free platform amplifies rounding ~10x per 700 steps: native and Python
    agree to 1e-12 over the first 1000 steps, and over 3200 steps differ no more than two
    Python runs whose start differs by one ulp in the start height or the rotor's speed (the
    rotor's phase is the touchiest: its ulp grows ~10x more than the height's)."""
    p = HopperParams()
    duration_s = 3200 * hm.resolved_timestep_s(p)  # 3200 steps
    native_run = run(p, duration_s=duration_s, seed=0, native=True)
    python_run = run(p, duration_s=duration_s, seed=0, native=False)
    first = slice(0, 1000 // python_run.stats["steps_per_sample"] + 1)
    head = [t.replace(**{k: getattr(t, k)[first] for k in
                         ("pos_m", "quat", "vel_m_s", "ang_vel_rad_s", "rotor_phase_rad",
                          "gap_m")}) for t in (native_run, python_run)]
    assert _relative_difference(*head) < 1e-12
    sensitivity = 0.0
    rotor = hm.build_model(p).jnt_dofadr[-1]  # the rotor's hinge, the last joint
    for key, dof in (("key_qpos", 2), ("key_qvel", rotor)):
        m = hm.build_model(p)  # one ulp more start height, or rotor speed (the touchiest)
        getattr(m, key)[0, dof] = np.nextafter(getattr(m, key)[0, dof], np.inf)
        nudged = run(p, duration_s=duration_s, seed=0, native=False, model=m)
        sensitivity = max(sensitivity, _relative_difference(nudged, python_run))
    assert sensitivity > 0
    assert _relative_difference(native_run, python_run) < 10 * sensitivity


def test_native_wrench_matches_reference_tilted_and_moving():
    m = hopper_mj.build_model()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    tilt = np.array([np.cos(0.05), np.sin(0.05), 0.0, 0.0])  # 0.1 rad roll
    d.qpos[3:7] = tilt
    d.qpos[2] = 0.0026  # lowest edge near the bed
    d.qvel[:6] = [0.1, -0.05, -0.3, 2.0, -3.0, 1.0]
    mujoco.mj_forward(m, d)
    status, force, torque = native.wrench(m, d)
    ref_force, ref_torque = aero.reference_wrench(m, d)
    assert status == 1
    np.testing.assert_allclose(force, ref_force, rtol=1e-13, atol=1e-18)
    np.testing.assert_allclose(torque, ref_torque, rtol=1e-13, atol=1e-20)
    assert np.abs(torque).max() > 0  # a tilted, rotating platform feels a torque


@pytest.mark.parametrize("joint", ["free", "planar"])
def test_native_generalized_force_equals_mj_applyFT(joint):
    """The callback's direct J^T product (the body's dof chain, cdof) gives what mj_applyFT
    gives for the same wrench, to rounding, on tilted, moving states near the bed."""
    m = hm.build_model(HopperParams(joint=joint))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(7)
    for _ in range(5):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qvel[:] = rng.normal(scale=0.2, size=m.nv)
        if joint == "free":
            q = d.qpos[3:7] + rng.normal(scale=0.05, size=4)
            d.qpos[3:7] = q / np.linalg.norm(q)
        d.qpos[2] += rng.uniform(0, 1e-3) if joint == "free" else 0.0
        mujoco.mj_forward(m, d)
        status, force, torque = native.wrench(m, d)
        assert status == 1
        got_status, qfrc = native.generalized_force(m, d)
        want = native.applied_by_mujoco(m, d, force, torque)
        assert got_status == 1 and np.abs(want).max() > 0
        np.testing.assert_allclose(qfrc, want, rtol=0, atol=1e-14 * np.abs(want).max())
        # the callback itself adds exactly that to qfrc_passive
        before = d.qfrc_passive.copy()
        native.library().hopper_aero_passive(ctypes.c_void_p(m._address),
                                             ctypes.c_void_p(d._address))
        np.testing.assert_array_equal(d.qfrc_passive, before + qfrc)


def _chain_model() -> mujoco.MjModel:
    """The law on a plate at the end of a chain: a hinge-and-slide arm, a body welded to it
    and the plate on a slide and a ball, just above a plane."""
    patches = aero.patch_grid(0.04, 0.04, 0.004, 4)
    law = aero.pack(body_id=3, bed_geom_id=0, mass_kg=0.01, omega_rad_s=1800.0, alpha_z=4.0,
                    alpha_x=0.5, amplitude_m=1e-4, cutoff="cubic", h=0.5, patches=patches)
    data = " ".join(map(repr, law.tolist()))
    xml = f"""<mujoco><worldbody><geom type="plane" size="1 1 0.1"/>
      <body pos="0 0 0.0522"><joint type="hinge" axis="0 1 0"/><joint type="slide" axis="1 0 0"/>
        <geom type="sphere" size="0.01" pos="0 0 0.03"/>
        <body pos="0.05 0 0"><geom type="sphere" size="0.01" pos="0 0 0.03"/>
          <body pos="0.05 0 -0.05"><joint type="slide" axis="0 0 1"/><joint type="ball"/>
            <geom type="box" size="0.02 0.02 0.002"/></body></body></body></worldbody>
      <custom><numeric name="{aero.NUMERIC_NAME}" data="{data}"/></custom>
      </mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def test_generalized_force_on_a_chain_of_bodies_equals_mj_applyFT():
    """The dof chain body by body (multi-joint bodies, a welded body between): what
    mj_applyFT gives for the native wrench, to rounding."""
    m = _chain_model()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(11)
    for _ in range(5):
        mujoco.mj_resetData(m, d)
        d.qvel[:] = rng.normal(scale=0.3, size=m.nv)
        mujoco.mj_forward(m, d)
        status, force, torque = native.wrench(m, d)
        got_status, qfrc = native.generalized_force(m, d)
        want = native.applied_by_mujoco(m, d, force, torque)
        assert status == got_status == 1 and np.count_nonzero(want) == m.nv
        np.testing.assert_allclose(qfrc, want, rtol=0, atol=1e-14 * np.abs(want).max())


@pytest.mark.parametrize("model", ["hopper", "chain"])
def test_the_law_reads_the_body_velocity_mj_objectVelocity_gives(model):
    """The callback computes the body's velocity itself, operation for operation as
    mj_objectVelocity: the same bits, on the hopper and at the end of a chain."""
    m = hm.build_model(HopperParams()) if model == "hopper" else _chain_model()
    d = mujoco.MjData(m)
    body = aero.law_of(m).body_id
    rng = np.random.default_rng(5)
    lib = native.library()
    for _ in range(50):
        mujoco.mj_resetData(m, d)
        d.qvel[:] = rng.normal(scale=0.5, size=m.nv)
        mujoco.mj_forward(m, d)
        got, want = np.empty(6), np.empty(6)
        lib.hopper_aero_body_velocity(m._address, d._address, body, got.ctypes.data)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, body, want, 0)
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("kw", [dict(), dict(joint="planar"), dict(aero_patches=3),
                                dict(aero_patches=5, substrate="millet", voltage_v=3.0),
                                dict(winkler_points=5)])
def test_plane_path_in_simd_lanes_and_in_plain_c_gives_the_same_bits(kw):
    """The cubic law on a plane runs four patches per AVX2 lane group where the processor
    has AVX2, else in plain C, and so do the Winkler bed's points: the same operations in
    the same order, so the same wrench to the bit (odd patch and point counts too, whose
    spare lanes carry weight 0 or are not added), and the Python law's to rounding; on
    states near, on and above the bed, tilted and rotating."""
    p = HopperParams(**kw)
    assert p.cutoff == "cubic" and p.bed == "plane"
    m = hm.build_model(p)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    free = m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    height = m.jnt_qposadr[0] + (2 if free else 1)
    for _ in range(300):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        d.qvel[:] += rng.normal(scale=0.3, size=m.nv)
        if free:
            q = d.qpos[3:7] + rng.normal(scale=0.05, size=4)
            d.qpos[3:7] = q / np.linalg.norm(q)
        d.qpos[height] += rng.uniform(-3e-4, 2e-3)  # into the soft contact and above it
        mujoco.mj_forward(m, d)
        status, force, torque = native.wrench(m, d)
        plain = native.wrench(m, d, simd=False)
        assert status == plain[0] == 1
        np.testing.assert_array_equal(np.concatenate([force, torque]),
                                      np.concatenate(plain[1:]))
        want = np.concatenate(aero.reference_wrench(m, d))
        got = np.concatenate([force, torque])
        assert np.abs(got - want).max() <= 1e-12 * np.abs(want).max()


def test_verify_rejects_a_law_that_disagrees():
    m = hopper_mj.build_model()

    def wrong(model, data):
        out = aero.reference_wrench(model, data)
        return None if out is None else (out[0] * (1 + 1e-9), out[1])

    with pytest.raises(NativeCallbackUnavailable, match="disagree"):
        native.verify(m, wrong)


def test_verify_does_not_call_an_installed_callback():
    m = hopper_mj.build_model()
    calls = []
    mujoco.set_mjcb_passive(lambda model, data: calls.append(1))
    try:
        native.verify(m, aero.reference_wrench)
    finally:
        mujoco.set_mjcb_passive(None)
    assert not calls


def test_batch_on_threads_is_bit_identical_to_one_by_one():
    configs = [dict(duration_s=0.03, seed=s, phi0_rad=0.4 * s) for s in range(3)]
    configs.append(dict(duration_s=0.03, seed=0, substrate="cornmeal", voltage_v=4.0))
    alone = [hopper_mj.simulate(**c) for c in configs]
    together = simulate_many(configs, nthread=2)
    for a, b in zip(alone, together, strict=True):
        for name in ("time_s", "qpos", "qvel", "gap_m", "normal_force_n", "takeoff_s",
                     "touchdown_s"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert not np.array_equal(alone[0].qpos, alone[1].qpos)  # the runs differ


def test_batch_groups_runs_of_different_lengths():
    out = simulate_many([dict(duration_s=0.01), dict(duration_s=0.02)], nthread=2)
    assert [len(t) for t in out] == [len(hopper_mj.simulate(duration_s=d)) for d in (0.01, 0.02)]


def test_batch_groups_runs_of_different_data_layouts():
    """A heightfield's model (more geoms) and a plane's of the same length: mujoco.rollout
    refuses them in one call, so they run in separate groups, each as if alone."""
    hf = dict(duration_s=0.01, bed="heightfield", substrate="millet", bed_length_m=0.12,
              bed_width_m=0.06, bed_behind_m=0.03)
    configs = [dict(duration_s=0.01), hf, dict(duration_s=0.01, seed=1)]
    out = simulate_many(configs, nthread=2)
    for c, t in zip(configs, out, strict=True):
        assert np.array_equal(t.qpos, hopper_mj.simulate(**c).qpos)


def test_batch_bad_input():
    with pytest.raises(ValueError, match="empty"):
        simulate_many([])
    with pytest.raises(ValueError, match="nthread"):
        simulate_many([{}], nthread=0)
    with pytest.raises(ValueError, match="configs\\[0\\]"):
        simulate_many([3])
    with pytest.raises(ValueError, match="unknown parameter"):
        simulate_many([dict(colour="red")])


def _in_subprocess(code: str, **env: str) -> subprocess.CompletedProcess:
    import os

    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, env={**os.environ, **env}, timeout=300)


def test_missing_compiler_is_a_clear_error_and_python_fallback_works(tmp_path):
    res = _in_subprocess(
        """
        import warnings
        import hopper_mj
        from hopper_mj.physics import native
        from hopper_mj.errors import NativeCallbackUnavailable
        try:
            native.library()
        except NativeCallbackUnavailable as exc:
            print("ERROR:", exc)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            t = hopper_mj.simulate(duration_s=0.005)
        print("FALLBACK:", abs(len(t) - 1 - 0.005 * t.sample_hz) <= 1, [str(x.message) for x in w])
        """,
        CC="/nonexistent/cc", HOPPER_MJ_CACHE=str(tmp_path / "cache"),
    )
    assert res.returncode == 0, res.stderr
    assert "ERROR: the native suction callback cannot be built: no C compiler" in res.stdout
    assert "/nonexistent/cc" in res.stdout and "apt-get install gcc" in res.stdout
    assert "FALLBACK: True" in res.stdout and "Python suction callback" in res.stdout


def test_library_built_for_another_mujoco_is_refused(tmp_path):
    res = _in_subprocess(
        """
        import mujoco
        from hopper_mj.physics import native
        from hopper_mj.errors import NativeCallbackUnavailable
        real = mujoco.mj_version()
        mujoco.mj_version = lambda: real + 1  # as if the wheel had changed under the build
        try:
            native.library()
        except NativeCallbackUnavailable as exc:
            print("ERROR:", exc)
        """,
        HOPPER_MJ_CACHE=str(tmp_path / "cache"), HOPPER_MJ_PLUGIN_AUTOLOAD="0",
    )  # (with import mujoco's autoload the real library would be registered first)
    assert res.returncode == 0, res.stderr
    assert "built against MuJoCo headers" in res.stdout and "rebuild" in res.stdout


def test_installed_native_true_raises_when_unavailable(monkeypatch):
    def unavailable():
        raise NativeCallbackUnavailable("no library here")

    monkeypatch.setattr(native, "passive_pointer", unavailable)
    m = hopper_mj.build_model()
    with pytest.raises(NativeCallbackUnavailable, match="no library here"):
        with callback.installed(m, native=True):
            pass
    with callback.installed(m, native=False):
        assert callback.active_kind() == "python"


@pytest.mark.filterwarnings("ignore:using the Python suction callback")
def test_a_model_failing_verification_runs_its_batch_on_one_thread(monkeypatch):
    """The compiled law disagreeing with the Python law on a model: the batch falls back to
    the Python law on one thread, with the warning, and the same trajectories."""
    def disagree(model, reference):
        raise NativeCallbackUnavailable("native and Python suction laws disagree (test)")

    configs = [dict(duration_s=0.02, seed=s) for s in (0, 1)]
    want = simulate_many(configs, nthread=1, native=False)
    monkeypatch.setattr(native, "verify", disagree)
    monkeypatch.setattr(callback, "_native_failure", [])
    with pytest.warns(UserWarning, match="one thread"):
        got = simulate_many(configs, nthread=2)
    for a, b in zip(got, want, strict=True):
        assert np.array_equal(a.qpos, b.qpos)


def test_verified_models_are_not_kept_alive():
    import gc
    import weakref

    m = hm.build_model(HopperParams())
    assert callback.native_pointer([m], native=None) is not None
    alive = weakref.ref(m)
    del m
    gc.collect()
    assert alive() is None


def test_stepping_runs_with_mujocos_profiling_timers_off_and_the_same_states():
    """callback.installed() switches off the clock the bindings give MuJoCo for its
    profiling timers (a quarter of the step) and restores it; the states do not depend on
    it (the same to the bit with the clock on)."""
    slot = native.time_callback_slot()
    clock = slot.value
    assert clock is not None  # the bindings' default
    m = hopper_mj.build_model()

    def run(with_clock: bool) -> tuple[np.ndarray, float]:
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, 0)
        with callback.installed(m):
            assert slot.value is None
            if with_clock:
                slot.value = clock
            try:
                mujoco.mj_step(m, d, nstep=500)
            finally:
                slot.value = None
        timer = float(d.timer[mujoco.mjtTimer.mjTIMER_STEP].duration)
        return np.concatenate([d.qpos, d.qvel]), timer

    state_off, timer_off = run(False)
    state_on, timer_on = run(True)
    assert slot.value == clock  # restored
    assert timer_off == 0 < timer_on
    np.testing.assert_array_equal(state_off, state_on)
