"""Frames per second of hopper_mj.render's pipeline against a bare mujoco.Renderer loop.

    .venv/bin/python benchmarks/bench_render.py [--backends egl osmesa] [--frames 200]
        [--width 640 --height 360] [--standin]

For each back-end (a child process with MUJOCO_GL set, since a process keeps the back-end
it first loads) it renders the same poses of the same render model from the same camera:

- bare: ``mujoco.Renderer(model)``; per frame ``update_scene(data, camera)`` + ``render()``
- pipeline: ``SceneRenderer`` per frame: pose, camera, ruler, text overlay, read-back
  (what ``render.video`` does per frame before encoding)
- pipeline, no ruler: the same without the ruler model's geoms
- video(): end to end, including H.264 encoding by ffmpeg (a second process)

and prints frames/s and the ratio to bare. Timings are wall-clock on a shared machine:
run it twice and read the ratios, not the digits. Never a pass/fail test.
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
    out: dict = {"backend": render.gl_backend(), "frames": n, "size": f"{w}x{h}"}

    def timed(fn) -> float:
        fn(min(10, n))  # warm up
        t0 = time.perf_counter()
        fn(n)
        return n / (time.perf_counter() - t0)

    ruler = (float(x.min()) - 0.05, float(x.max()) + 0.05, float(tr.led_pos_m[:, 1].mean()),
             0.02)
    with scene.SceneRenderer(tr.model(), w, h, ruler=ruler, elevation_deg=8.0) as sr, \
            scene.SceneRenderer(tr.model(), w, h, ruler=None, elevation_deg=8.0) as sr0:
        model = sr.model  # the same render model (framebuffer, lens, shadow map) for bare
        data = mujoco.MjData(model)
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.azimuth, cam.elevation, cam.distance = 90.0, -8.0, sr.distance_for(0.08)
        bare = mujoco.Renderer(model, h, w)

        def run_bare(k: int) -> None:
            for i in idx[:k]:
                data.qpos[:] = tr.qpos[i]
                mujoco.mj_kinematics(model, data)
                mujoco.mj_camlight(model, data)
                cam.lookat[:] = (x[i], tr.led_pos_m[i, 1], 0.008)
                bare.update_scene(data, cam)
                bare.render()

        def run_pipeline(r: scene.SceneRenderer):
            def go(k: int) -> None:
                for i in idx[:k]:
                    r.set_qpos(tr.qpos[i])
                    r.look_at(x[i], tr.led_pos_m[i, 1], 0.008, 0.08)
                    r.render(("time\nspeed\ngap", f"{i:8.1f} ms\n{i:6.1f} cm/s\n{i:6.3f} mm"))
            return go

        out["bare_fps"] = timed(run_bare)
        out["pipeline_fps"] = timed(run_pipeline(sr))
        out["pipeline_no_ruler_fps"] = timed(run_pipeline(sr0))
        bare.close()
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
               "--width", str(args.width), "--height", str(args.height)]
        cmd += ["--standin"] if args.standin else []
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            print(f"{name}: failed\n{proc.stderr[-2000:]}")
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        bare = r["bare_fps"]
        print(f"{r['backend']:>7} {r['size']} x {r['frames']} frames: bare mujoco.Renderer "
              f"{bare:7.1f} fps | pipeline {r['pipeline_fps']:7.1f} fps "
              f"({r['pipeline_fps'] / bare:.0%}) | no ruler {r['pipeline_no_ruler_fps']:7.1f} "
              f"fps ({r['pipeline_no_ruler_fps'] / bare:.0%}) | video() with H.264 "
              f"{r['video_fps']:7.1f} fps ({r['video_fps'] / bare:.0%})")


if __name__ == "__main__":
    main()
