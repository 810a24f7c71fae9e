"""Frames per second of hopper_mj.render's pipeline against a bare mujoco.Renderer loop.

    .venv/bin/python benchmarks/bench_render.py [--backends egl osmesa] [--frames 200]
        [--width 640 --height 360] [--repeats 5] [--standin]

For each back-end (a child process with MUJOCO_GL set, since a process keeps the back-end
it first loads) it renders the same poses of the same scene from the same camera. The
scene is the pipeline's render model (``SceneRenderer.model``: textured bed, emissive LED,
hidden sites, the ruler baked in as textured boxes; no shadows, as in ``render.video``'s
default), so the bare loop draws exactly what the pipeline draws:

- bare: ``mujoco.Renderer(render_model)``; per frame pose (``mj_kinematics`` +
  ``mj_camlight``), ``update_scene(data, camera)``, ``render()``
- pipeline: ``SceneRenderer`` per frame: pose, camera, text overlay, read-back (what
  ``render.video`` does per frame before encoding)
- the same two on the render model with shadows (``shadows=True``, a 1024 px shadow map)
- video(): end to end, including H.264 encoding by ffmpeg (a second process)

Bare and pipeline runs alternate ``--repeats`` times; it prints the median frames/s of
each, the median and each run's pipeline/bare ratio, and the ratio by this process's CPU
time (GL threads included), which other processes' load disturbs less. Timings are
wall-clock on a shared machine: read the ratios, not the digits. Never a pass/fail test.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def trajectory(standin: bool):
    if standin:
        from hopper_mj.render import _standin

        return _standin.standin_trajectory(0.25, 4000.0)
    import hopper_mj

    return hopper_mj.simulate(substrate="poppy", voltage_v=5.5, duration_s=0.25, seed=0,
                              sample_hz=4000.0)


def child(args: argparse.Namespace) -> dict:
    import mujoco

    from hopper_mj import render
    from hopper_mj.render import _common, scene

    tr = trajectory(args.standin)
    w, h, n = args.width, args.height, args.frames
    idx = np.arange(n) % tr.time_s.size
    x = _common.platform_pos(tr)[:, 0]
    y_led = float(tr.led_pos_m[:, 1].mean())
    field = 0.08
    out: dict = {"backend": render.gl_backend(), "frames": n, "size": f"{w}x{h}",
                 "repeats": args.repeats}
    spec = _common.scene_spec(tr)
    ruler = (float(x.min()) - 0.05, float(x.max()) + 0.05, y_led, 0.02)
    look = scene.bed_look(tr.params)
    tpm = scene.ruler_texels_per_mm(w, field)

    def bare_loop(model: mujoco.MjModel, distance: float):
        """mujoco.Renderer on the pipeline's own render model, same poses and camera."""
        data = mujoco.MjData(model)
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.azimuth, cam.elevation, cam.distance = 90.0, -8.0, distance
        bare = mujoco.Renderer(model, h, w)

        def go(k: int) -> None:
            for i in idx[:k]:
                data.qpos[:] = tr.qpos[i]
                mujoco.mj_kinematics(model, data)
                mujoco.mj_camlight(model, data)
                cam.lookat[:] = (x[i], y_led, 0.008)
                bare.update_scene(data, cam)
                bare.render()
        return go, bare

    def pipeline_loop(r: scene.SceneRenderer):
        def go(k: int) -> None:
            for i in idx[:k]:
                r.set_qpos(tr.qpos[i])
                r.look_at(x[i], y_led, 0.008, field)
                r.render(("time\nspeed\ngap", f"{i:8.1f} ms\n{i:6.1f} cm/s\n{i:6.3f} mm"))
        return go

    def fps(fn) -> tuple[float, float]:
        """(frames per wall second, frames per CPU second of this process, GL threads
        included: less sensitive to other processes on a shared machine)."""
        t0, c0 = time.perf_counter(), time.process_time()
        fn(n)
        return n / (time.perf_counter() - t0), n / (time.process_time() - c0)

    for label, shadows in (("", False), ("shadows_", True)):
        with scene.SceneRenderer(spec, w, h, bed=look, ruler=ruler, elevation_deg=8.0,
                                 ruler_texels_per_mm=tpm, shadows=shadows) as sr:
            bare_go, bare = bare_loop(sr.model, sr.distance_for(field))
            pipe_go = pipeline_loop(sr)
            bare_go(min(10, n))  # warm up both
            pipe_go(min(10, n))
            b, p = [], []
            for _ in range(args.repeats):  # interleaved, so load changes hit both alike
                b.append(fps(bare_go))
                p.append(fps(pipe_go))
            bare.close()
        b, p = np.array(b), np.array(p)
        out[label + "bare_fps"] = float(np.median(b[:, 0]))
        out[label + "pipeline_fps"] = float(np.median(p[:, 0]))
        out[label + "ratios"] = (p[:, 0] / b[:, 0]).tolist()
        out[label + "cpu_ratio"] = float(np.median(p[:, 1] / b[:, 1]))
        out[label + "geoms"] = int(sr.model.ngeom)
    with tempfile.TemporaryDirectory() as tmp:
        dur = (n - 1) / 4000.0
        t0 = time.perf_counter()
        render.video(tr, Path(tmp) / "b.mp4", fps=40, slowmo=100, width=w, height=h,
                     duration_s=dur)
        out["video_fps"] = n / (time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backends", nargs="+", default=["egl", "osmesa"])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--repeats", type=int, default=5, help="interleaved bare/pipeline runs")
    ap.add_argument("--standin", action="store_true", help="stand-in model (no simulation)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args)))
        return
    for name in args.backends:
        env = {**os.environ, "MUJOCO_GL": name}
        env.pop("PYOPENGL_PLATFORM", None)
        cmd = [sys.executable, __file__, "--child", "--frames", str(args.frames),
               "--width", str(args.width), "--height", str(args.height),
               "--repeats", str(args.repeats)]
        cmd += ["--standin"] if args.standin else []
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            print(f"{name}: failed\n{proc.stderr[-2000:]}")
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        for label, what in (("", "video()'s"), ("shadows_", "+shadows")):
            bare, pipe = r[label + "bare_fps"], r[label + "pipeline_fps"]
            ratios = r[label + "ratios"]
            print(f"{r['backend']:>7} {r['size']} {what:>10} ({r[label + 'geoms']} geoms), "
                  f"{r['repeats']} x {r['frames']} frames: bare mujoco.Renderer {bare:6.1f} fps"
                  f" | pipeline {pipe:6.1f} fps | pipeline/bare: median {np.median(ratios):.0%}"
                  f" (runs {', '.join(f'{q:.0%}' for q in ratios)}), CPU time "
                  f"{r[label + 'cpu_ratio']:.0%}")
        print(f"{r['backend']:>7} video() with H.264 encoding: {r['video_fps']:6.1f} fps "
              f"({r['video_fps'] / r['bare_fps']:.0%} of bare)")

if __name__ == "__main__":
    main()
