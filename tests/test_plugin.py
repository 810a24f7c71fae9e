"""The engine plugin "hopper.suction" against the mjcb_passive callback, and the rule that
the two never apply the suction together (the callbacks stand down on a plugin model)."""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import mujoco
import numpy as np
import pytest

import hopper_mj
from hopper_mj.physics import callback, native
from hopper_mj.physics import model as hm
from hopper_mj.physics.params import HopperParams

STEPS = 3000  # ~17 motor periods at the default timestep: the landing and steady hops
CONFIGS = [{}, {"joint": "planar", "drive": "dc"},
           {"bed": "heightfield", "bed_length_m": 0.12, "bed_slope_deg": 10.0},
           {"substrate": "millet", "voltage_v": 3.0, "cutoff": "cubic"}]


def _states(model: mujoco.MjModel, *, install: bool, native_law: bool | None = True,
            chunks: int = 10) -> np.ndarray:
    """(qpos, qvel) after each of ``chunks`` equal parts of STEPS steps from the keyframe,
    with the suction callback installed or not."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key(hm.KEYFRAME).id)
    out = []
    with callback.installed(model, native=native_law) if install else _nothing():
        for _ in range(chunks):
            mujoco.mj_step(model, d, nstep=STEPS // chunks)
            out.append(np.concatenate([d.qpos, d.qvel]))
    assert all(w.number == 0 for w in d.warning)
    return np.array(out)


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def _max_relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b).max(axis=0), 1e-300)))


@pytest.mark.parametrize("kw", CONFIGS)
def test_plugin_equals_callback_over_a_run(kw):
    """The same C law through the plugin and through the callback: qpos/qvel equal to
    1e-12 relative over STEPS steps (in fact bit for bit: one implementation, added to
    qfrc_passive at the same point); and the suction matters (without either, far off)."""
    p = HopperParams(**kw)
    with_plugin = hm.build_spec(p, suction_plugin=True).compile()
    plain = hm.build_model(p)
    assert native.carries_suction_plugin(with_plugin)
    assert not native.carries_suction_plugin(plain)
    by_plugin = _states(with_plugin, install=False)
    by_callback = _states(plain, install=True)
    assert _max_relative(by_plugin, by_callback) <= 1e-12
    assert np.array_equal(by_plugin, by_callback)
    assert _max_relative(_states(plain, install=False), by_callback) > 1e-3


def test_plugin_from_the_mjcf_text_equals_the_callback_on_the_same_text():
    """What a MuJoCo tool loads: the exported MJCF with the plugin, stepped by MuJoCo alone,
    against the same MJCF without it under the callback (both with MJCF's 6 digits)."""
    p = HopperParams()
    native.load_plugin()
    a = mujoco.MjModel.from_xml_string(hm.to_xml(p))
    b = mujoco.MjModel.from_xml_string(hm.to_xml(p, suction_plugin=False))
    assert native.carries_suction_plugin(a) and not native.carries_suction_plugin(b)
    assert np.array_equal(_states(a, install=False), _states(b, install=True))


@pytest.mark.parametrize("native_law", [True, False])
def test_callbacks_stand_down_on_a_plugin_model(native_law):
    """Installing either callback while a plugin model steps changes nothing: never twice."""
    with_plugin = hm.build_spec(HopperParams(), suction_plugin=True).compile()
    alone = _states(with_plugin, install=False, chunks=2)
    both = _states(with_plugin, install=True, native_law=native_law, chunks=2)
    assert np.array_equal(alone, both)
    assert callback.applied_by_plugin(with_plugin)


def test_models_for_simulations_leave_the_plugin_out_and_files_carry_it():
    assert not native.carries_suction_plugin(hopper_mj.build_model())
    assert not native.carries_suction_plugin(hm.build_model(HopperParams(joint="planar")))
    assert 'plugin="hopper.suction"' in hm.to_xml(HopperParams())
    assert "hopper.suction" not in hm.to_xml(HopperParams(), scene=False)  # no bed
    assert "hopper.suction" not in hm.to_xml(HopperParams(), suction_plugin=False)
    text = (Path(hm.MODELS_DIR) / "scene_plane.xml").read_text()
    assert 'plugin="hopper.suction"' in text
    assert "hopper.suction" not in (Path(hm.MODELS_DIR) / "hopper.xml").read_text()


def test_load_plugin_returns_the_library_and_registers_both_plugins():
    path = hopper_mj.load_plugin()
    assert Path(path).is_file() and path == native.load_plugin()
    assert native.library().hopper_suction_slot() >= 0
    assert native.library().hopper_plugins_registered() == 1


def test_the_plugin_refuses_a_model_without_the_law(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes the plugin's warning to ./MUJOCO_LOG.TXT
    native.load_plugin()
    xml = ('<mujoco><extension><plugin plugin="hopper.suction"><instance name="s"/></plugin>'
           '</extension><worldbody><body><freejoint/><geom size="0.01"/></body></worldbody>'
           '</mujoco>')
    with pytest.raises(ValueError, match="plugin->init failed"):
        mujoco.MjModel.from_xml_string(xml)


def _python(code: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, env={**os.environ, **env}, timeout=300,
                          cwd=Path(hm.MODELS_DIR).parent)


def test_another_process_loads_the_library_by_path():
    """What another MuJoCo tool does: mj_loadPluginLibrary(path), then load the file. Without
    it (and with the entry point off), MuJoCo names the missing plugin."""
    path = native.load_plugin()
    code = f"""
        import mujoco
        try:
            mujoco.MjModel.from_xml_path("models/scene_plane.xml")
        except ValueError as exc:
            print("BEFORE:", str(exc).splitlines()[0])
        mujoco.mj_loadPluginLibrary({path!r})
        m = mujoco.MjModel.from_xml_path("models/scene_plane.xml")
        print("AFTER:", m.nplugin)
        """
    res = _python(code, HOPPER_MJ_PLUGIN_AUTOLOAD="0")
    assert res.returncode == 0, res.stderr
    assert "BEFORE: XML Error: plugin hopper.suction not found" in res.stdout
    assert "AFTER: 1" in res.stdout


def test_a_second_copy_of_the_library_is_refused_not_fatal(tmp_path):
    """Loading another build while the plugins are registered would make MuJoCo abort the
    process ("already registered"): the loader says so instead."""
    code = """
        import mujoco
        from hopper_mj.physics import native
        from hopper_mj.errors import NativeCallbackUnavailable
        native.load_plugin()
        real = mujoco.mj_version()
        mujoco.mj_version = lambda: real + 1  # another build's name: another file
        native.library.cache_clear()
        try:
            native.library()
        except NativeCallbackUnavailable as exc:
            print("REFUSED:", exc)
        """
    res = _python(code, HOPPER_MJ_CACHE=str(tmp_path / "cache"))
    assert res.returncode == 0, res.stderr
    assert "REFUSED: the hopper plugins are already registered" in res.stdout


def _entry_point_installed() -> bool:
    eps = importlib.metadata.entry_points(group="mujoco.plugins")
    return any(ep.value == "hopper_mj.physics.native:autoload" for ep in eps)


@pytest.mark.skipif(not _entry_point_installed(),
                    reason="the mujoco.plugins entry point is not installed (pip install -e .)")
def test_import_mujoco_loads_the_plugins_through_the_entry_point():
    res = _python("""
        import mujoco
        m = mujoco.MjModel.from_xml_path("models/scene_plane.xml")
        print("LOADED:", m.nplugin)
        """)
    assert res.returncode == 0, res.stderr
    assert "LOADED: 1" in res.stdout


@pytest.mark.skipif(not _entry_point_installed(),
                    reason="the mujoco.plugins entry point is not installed (pip install -e .)")
@pytest.mark.parametrize("module", ["hopper_mj.physics.native", "hopper_mj.physics.aero"])
def test_the_entry_point_loads_when_a_module_it_imports_is_imported_first(module):
    """``from hopper_mj.physics import native`` before anything else imports mujoco: its
    entry point then imports native itself, which must not be half-imported (it once was,
    and the plugins were not loaded: "partially initialized module")."""
    res = _python(f"""
        import warnings
        warnings.simplefilter("error")
        import {module}
        import mujoco
        m = mujoco.MjModel.from_xml_path("models/scene_plane.xml")
        print("LOADED:", m.nplugin)
        """)
    assert res.returncode == 0, res.stderr
    assert "LOADED: 1" in res.stdout
