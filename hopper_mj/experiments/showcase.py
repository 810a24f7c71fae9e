"""A few small pictures that show what hopper_mj.render makes, from one 2 s run on poppy
seeds at 5.5 V (the paper's Fig. wiggle conditions): a long exposure, a video frame and the
x-z path figure beside the 2D model's. Rerun with
``python -m hopper_mj.experiments.showcase [out_dir]``."""

from __future__ import annotations

import os
from pathlib import Path

import reduced
from hopper_core.validate import parse_out_dir
from hopper_mj.engine.runner import simulate
from hopper_mj.experiments.crosscheck.mapping import reduced_params_for
from hopper_mj.render import exposure, figures, videos

DEFAULT_DIR = Path("renders/showcase")
SETTLE_S = 0.1  # skip the landing at the start of the run
EXPOSURE_S = 2.0  # the paper's exposure
XZ_PERIODS = 30.0


def showcase(out_dir: str | os.PathLike = DEFAULT_DIR, *, seed: int = 0,
             joint: str = "free") -> list[Path]:
    """Simulate poppy at 5.5 V for 2.1 s and write, into ``out_dir`` (each with its JSON
    sidecar): ``poppy_5v5_exposure.png`` (a 2 s dark-room long exposure of the LED),
    ``poppy_5v5_frame.png`` (a slow-motion video frame with the ruler and overlay) and
    ``poppy_5v5_xz.png`` (the LED's x-z path beside the reduced model's). Returns the
    image paths. ``joint="planar"`` gives the paper's 2D picture (x and z slides only)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tr = simulate(substrate="poppy", voltage_v=5.5, duration_s=SETTLE_S + EXPOSURE_S,
                  seed=seed, sample_hz=10000.0, joint=joint)
    red = reduced.simulate(reduced_params_for(tr.params), periods=2 * XZ_PERIODS, dtau=0.01)
    return [
        exposure.long_exposure(tr, out / "poppy_5v5_exposure.png", exposure_s=EXPOSURE_S,
                               start_s=SETTLE_S, width=1200, height=300),
        videos.video_frame(tr, out / "poppy_5v5_frame.png", time_s=SETTLE_S + 1.0,
                           width=640, height=360),
        figures.xz_path_figure(tr, out / "poppy_5v5_xz.png", periods=XZ_PERIODS,
                               reduced_tau_x_z=(red.tau, red.x, red.z)),
    ]


def main(argv: list[str] | None = None) -> None:
    out_dir = parse_out_dir(__doc__.splitlines()[0], str(DEFAULT_DIR), argv)
    for p in showcase(out_dir):
        print(p, f"{p.stat().st_size / 1024:.0f} KB")


if __name__ == "__main__":
    main()
