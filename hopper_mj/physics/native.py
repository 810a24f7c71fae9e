"""The native (C) suction callback: built on first use, loaded through ctypes, verified.

The C source ``aero_native.c`` (beside this file) implements exactly the law of
:mod:`hopper_mj.physics.aero`, reading the same ``hopper_aero`` numeric field through the
mjModel/mjData pointers MuJoCo hands it. It is compiled once per (MuJoCo version, source)
with the system C compiler against the headers inside the installed mujoco wheel, and
linked to the wheel's own libmujoco, into a cache directory (``$HOPPER_MJ_CACHE`` or
``~/.cache/hopper-mj``) by :func:`hopper_core.cbuild.build_shared`. Nothing else is needed on a
fresh machine than a C compiler.

A native callback runs without the GIL, so it costs a small fraction of the MuJoCo step
(docs/native.md, Speed) and lets ``mujoco.rollout`` run threads. Loading checks that the
library was built against the headers of the MuJoCo that is running; :func:`verify` checks,
per model, that the native wrench equals the Python reference (and the generalized force
mj_applyFT of it). Any failure raises
:class:`hopper_mj.errors.NativeCallbackUnavailable` with what to do.
"""

from __future__ import annotations

import _ctypes
import ctypes
import functools
import os
from pathlib import Path

import mujoco
import numpy as np

from hopper_core.cbuild import BuildError, build_shared
from hopper_mj.errors import NativeCallbackUnavailable
from hopper_mj.physics import aero

SOURCE = Path(__file__).with_name("plugins.c")  # includes the law, aero_native.c
LAW_SOURCE = Path(__file__).with_name("aero_native.c")
SUCTION_PLUGIN = "hopper.suction"  # the law as an engine plugin (plugins.c)
AUTOLOAD_ENV = "HOPPER_MJ_PLUGIN_AUTOLOAD"  # 0: import mujoco does not load it


def mujoco_dir() -> Path:
    """The installed mujoco package directory (headers in include/, libmujoco.so.*)."""
    return Path(mujoco.__file__).parent


def _libmujoco() -> Path:
    libs = sorted(mujoco_dir().glob("libmujoco.so*"))
    if not libs:
        raise NativeCallbackUnavailable(
            f"no libmujoco.so in {mujoco_dir()}; reinstall mujoco, or use native=False"
        )
    return libs[0]


def layout_defines() -> list[str]:
    """The ``hopper_aero`` numeric layout of :mod:`hopper_mj.physics.aero`, handed to the C
    source as macros (one definition of the layout, in Python)."""
    return [f"-DHOPPER_LAYOUT_VERSION={aero.LAYOUT_VERSION}",
            f"-DHOPPER_HEADER_SIZE={aero.HEADER_SIZE}",
            f"-DHOPPER_PATCH_STRIDE={aero.PATCH_STRIDE}"]


def compile_args() -> list[str]:
    """What the law's C source is compiled with besides the flags: the wheel's headers, the
    numeric layout, and the running libmujoco (linked, with its rpath)."""
    lib = _libmujoco()
    return [f"-I{mujoco_dir() / 'include'}", *layout_defines(), str(lib),
            f"-Wl,-rpath,{lib.parent}"]


def build(*, force: bool = False) -> Path:
    """Compile the native library (``plugins.c`` with ``aero_native.c``) against the running
    wheel's headers and libmujoco (cached per MuJoCo version and source by
    :func:`hopper_core.cbuild.build_shared`)."""
    include = mujoco_dir() / "include"
    try:
        return build_shared(
            SOURCE, name=f"hopper_aero_mj{mujoco.mj_version()}", extra_args=compile_args(),
            depends=[LAW_SOURCE, include / "mujoco" / "mjmodel.h",
                     include / "mujoco" / "mjdata.h", include / "mujoco" / "mjplugin.h"],
            key=mujoco.__version__, force=force,
        )
    except BuildError as exc:
        raise NativeCallbackUnavailable(
            f"the native suction callback cannot be built: {exc}; use native=False meanwhile"
        ) from exc


_loaded: set[str] = set()  # the library files this module has loaded in this process


def plugins_registered() -> bool:
    """Whether MuJoCo (this process) has the plugin "hopper.suction" registered, by any
    library (asked of libmujoco itself)."""
    mj = ctypes.CDLL(str(_libmujoco()))  # the libmujoco already loaded: the same handle
    mj.mjp_getPlugin.restype = ctypes.c_void_p
    mj.mjp_getPlugin.argtypes = [ctypes.c_char_p, ctypes.POINTER(ctypes.c_int)]
    slot = ctypes.c_int(-1)
    return mj.mjp_getPlugin(SUCTION_PLUGIN.encode(), ctypes.byref(slot)) is not None


@functools.cache
def _libmujoco_handle() -> ctypes.CDLL:
    """The running libmujoco (the handle of the library the bindings loaded)."""
    return ctypes.CDLL(str(_libmujoco()))


def time_callback_slot() -> ctypes.c_void_p:
    """libmujoco's global ``mjcb_time`` (the clock of MuJoCo's profiling timers) as a
    ctypes view: ``.value`` is the C function MuJoCo calls, None for none."""
    return ctypes.c_void_p.in_dll(_libmujoco_handle(), "mjcb_time")


def _load(path: Path) -> ctypes.CDLL:
    """ctypes.CDLL of the library at ``path``, refusing to load a second copy: its
    constructor would register the plugins again, which MuJoCo answers with a fatal error
    ("plugin 'hopper.suction' is already registered") that aborts the process."""
    if str(path) not in _loaded and plugins_registered():
        raise NativeCallbackUnavailable(
            f"the hopper plugins are already registered in this process by another copy of "
            f"the native library than {path} (a build of other sources or another MuJoCo, or "
            "a file loaded by mj_loadPluginLibrary): a second copy would abort MuJoCo; load "
            "hopper_mj's own only (hopper_mj.load_plugin()), e.g. with "
            f"{AUTOLOAD_ENV}=0 and in a fresh process")
    lib = ctypes.CDLL(str(path))
    _loaded.add(str(path))
    return lib


@functools.cache
def library() -> ctypes.CDLL:
    """The loaded library (built if needed), checked against the running MuJoCo."""
    lib = _load(build())
    lib.hopper_aero_header_version.restype = ctypes.c_int
    lib.hopper_aero_layout_version.restype = ctypes.c_int
    lib.hopper_aero_wrench.restype = ctypes.c_int
    lib.hopper_aero_wrench.argtypes = [ctypes.c_void_p, ctypes.c_void_p,
                                       ctypes.c_void_p, ctypes.c_void_p]
    lib.hopper_aero_wrench_scalar.restype = ctypes.c_int
    lib.hopper_aero_wrench_scalar.argtypes = lib.hopper_aero_wrench.argtypes
    lib.hopper_aero_simd.restype = ctypes.c_int
    lib.hopper_aero_body_velocity.restype = None
    lib.hopper_aero_body_velocity.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int,
                                              ctypes.c_void_p]
    lib.hopper_aero_qfrc.restype = ctypes.c_int
    lib.hopper_aero_qfrc.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    lib.hopper_bed_net_force.restype = ctypes.c_int
    lib.hopper_bed_net_force.argtypes = [ctypes.c_void_p, ctypes.c_int, *[ctypes.c_void_p] * 5]
    lib.hopper_suction_in_model.restype = ctypes.c_int
    lib.hopper_suction_in_model.argtypes = [ctypes.c_void_p]
    lib.hopper_suction_slot.restype = ctypes.c_int
    header, running = lib.hopper_aero_header_version(), mujoco.mj_version()
    if header != running:
        raise NativeCallbackUnavailable(
            f"native callback built against MuJoCo headers {header} but MuJoCo {running} is "
            "running; rebuild it (hopper_mj.physics.native.build(force=True)) or use native=False"
        )
    if lib.hopper_aero_layout_version() != aero.LAYOUT_VERSION:
        raise NativeCallbackUnavailable("native callback reads another hopper_aero layout")
    return lib


def load_plugin() -> str:
    """Build (once per MuJoCo version and source) and load the native library, which
    registers the engine plugins "hopper.suction" and "hopper.coulomb" with the MuJoCo of
    this process; returns the library's path.

    Call it before loading an MJCF that carries the plugin (``models/scene_plane.xml``) in
    this process. Another MuJoCo program loads the same file with
    ``mj_loadPluginLibrary(path)`` (or finds it in its ``plugin/`` directory); the library
    is linked to the libmujoco of the installed wheel, so it suits programs of that version.
    """
    return str(library()._name)


def autoload() -> None:
    """The ``mujoco.plugins`` entry point (pyproject.toml): ``import mujoco`` calls it, so
    every MuJoCo Python tool of this environment (``python -m mujoco.viewer``, ...) has the
    plugins. Builds the library if needed; does nothing when ``$HOPPER_MJ_PLUGIN_AUTOLOAD``
    is 0, and nothing (silently) when the library cannot be built or loaded: then loading a
    model with the plugin fails with MuJoCo's "unknown plugin", and :func:`load_plugin`
    says why. Leaves :func:`library`'s cache alone (its checks run again on first use)."""
    if os.environ.get(AUTOLOAD_ENV, "1").strip() == "0":
        return
    try:
        library.__wrapped__()
    except (NativeCallbackUnavailable, OSError):
        pass


def carries_suction_plugin(model: mujoco.MjModel) -> bool:
    """Whether ``model`` has an instance of the "hopper.suction" engine plugin (then the
    plugin applies the suction, and the callback stands down on it)."""
    if model.nplugin == 0:
        return False
    return bool(library().hopper_suction_in_model(model._address))


def passive_pointer() -> _ctypes.CFuncPtr:
    """The C ``mjcb_passive`` function, as a ctypes pointer for ``mujoco.set_mjcb_passive``."""
    return library().hopper_aero_passive


def dry_passive_pointer() -> _ctypes.CFuncPtr:
    """A benchmark-only ``mjcb_passive``: evaluates the law as the real callback does but adds
    nothing to ``qfrc_passive`` (the callback's own cost, without the physics it adds)."""
    return library().hopper_aero_passive_dry


def wrench(model: mujoco.MjModel, data: mujoco.MjData, *, simd: bool = True
           ) -> tuple[int, np.ndarray, np.ndarray]:
    """(status, force, torque) of the native law now (status 1: applied, 0: none, -1: bad bed).

    ``simd=False`` evaluates the cubic law on a plane in plain C instead of the AVX2 lanes
    the library takes where the processor has them (:func:`simd_path`): the same operations
    in the same order, so the same bits (tested)."""
    force, torque = np.zeros(3), np.zeros(3)
    lib = library()
    fn = lib.hopper_aero_wrench if simd else lib.hopper_aero_wrench_scalar
    status = fn(model._address, data._address, force.ctypes.data, torque.ctypes.data)
    return status, force, torque


def bed_net_force_n(model: mujoco.MjModel, pos: np.ndarray, quat: np.ndarray,
                    lin_vel: np.ndarray, ang_vel: np.ndarray) -> np.ndarray | None:
    """The Winkler bed's net force (n, 3; N, world) in recorded states (n, 3 / 4 / 3 / 3),
    evaluated by the library as :meth:`hopper_mj.physics.aero.AeroLaw.bed_net_force_n`
    does (the recorder's fast path); None where the model's law has no Winkler bed."""
    rows = [np.ascontiguousarray(a, dtype=float) for a in (pos, quat, lin_vel, ang_vel)]
    n = len(rows[0])
    names = ("pos", "quat", "lin_vel", "ang_vel")
    for name, a, width in zip(names, rows, (3, 4, 3, 3), strict=True):
        if a.shape != (n, width):  # the C code reads n rows of each
            raise ValueError(f"{name} has shape {a.shape}; give ({n}, {width}) for {n} states")
    out = np.zeros((n, 3))
    status = library().hopper_bed_net_force(model._address, n, *(a.ctypes.data for a in rows),
                                            out.ctypes.data)
    return out if status == 1 else None


def simd_path() -> bool:
    """Whether the library evaluates the cubic law on a plane in AVX2 registers here."""
    return bool(library().hopper_aero_simd())


def generalized_force(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[int, np.ndarray]:
    """(status, qfrc): the native law's generalized force now, as the callback adds it to
    ``qfrc_passive`` (through the body's dof chain, not mj_applyFT; see aero_native.c)."""
    qfrc = np.zeros(model.nv)
    status = library().hopper_aero_qfrc(model._address, data._address, qfrc.ctypes.data)
    return status, qfrc


def applied_by_mujoco(model: mujoco.MjModel, data: mujoco.MjData, force: np.ndarray,
                      torque: np.ndarray) -> np.ndarray:
    """mj_applyFT of (force, torque) at the law's body origin: what
    :func:`generalized_force` must equal to rounding."""
    law = aero.law_of(model)
    if law is None:
        raise ValueError("model has no hopper_aero law: no body to apply the wrench to")
    body = law.body_id
    qfrc = np.zeros(model.nv)
    mujoco.mj_applyFT(model, data, force, torque, data.xpos[body], body, qfrc)
    return qfrc


def verify(model: mujoco.MjModel, reference, *, rtol: float = 1e-12) -> None:
    """Check the native wrench equals ``reference(model, data)`` (the Python law) on states
    of ``model``: at rest, moving, tilted and rotating, near and far from the bed.

    ``reference`` returns (force, torque) or None when the model has no law. Also checks
    that the generalized force the callback adds equals mj_applyFT of that wrench. Raises
    NativeCallbackUnavailable on any disagreement (then use native=False and report it).
    """
    previous = mujoco.get_mjcb_passive()
    mujoco.set_mjcb_passive(None)  # the checks' mj_forward must not call anyone's callback
    try:
        _verify(model, reference, rtol)
    finally:
        mujoco.set_mjcb_passive(previous)


def _verify(model: mujoco.MjModel, reference, rtol: float) -> None:
    rng = np.random.default_rng(12345)
    data = mujoco.MjData(model)
    for trial in range(6):
        if model.nkey:
            mujoco.mj_resetDataKeyframe(model, data, 0)
        else:
            mujoco.mj_resetData(model, data)
        if trial:
            data.qvel[:] += rng.normal(scale=0.05, size=model.nv)
            if model.nq >= 7 and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE:
                q = data.qpos[3:7] + rng.normal(scale=0.05, size=4)
                data.qpos[3:7] = q / np.linalg.norm(q)
                data.qpos[2] += rng.uniform(0, 1e-3)
        mujoco.mj_forward(model, data)
        ref = reference(model, data)
        status, force, torque = wrench(model, data)
        if ref is None:
            if status == 1:
                raise NativeCallbackUnavailable("native law applies a force the reference does not")
            continue
        if status != 1:
            raise NativeCallbackUnavailable(
                f"native law cannot evaluate this model (status {status}: the bed kind is not "
                "supported natively); use native=False"
            )
        want = np.concatenate(ref)
        got = np.concatenate([force, torque])
        scale = max(np.abs(want).max(), 1e-300)
        if np.abs(got - want).max() > rtol * scale:
            raise NativeCallbackUnavailable(
                f"native and Python suction laws disagree (max diff {np.abs(got - want).max():.3g}"
                f" on a wrench of {scale:.3g}); use native=False and report this"
            )
        _, qfrc = generalized_force(model, data)
        want = applied_by_mujoco(model, data, force, torque)
        scale = max(np.abs(want).max(), 1e-300)
        if np.abs(qfrc - want).max() > rtol * scale:
            raise NativeCallbackUnavailable(
                f"native generalized force differs from mj_applyFT of its wrench (max diff "
                f"{np.abs(qfrc - want).max():.3g} on {scale:.3g}); use native=False and report this"
            )
