"""The ``hopper-mj`` command: every job of the project from a terminal.

Each subcommand has ``--help``. Bad input is one line on stderr and exit status 2, never a
traceback; Ctrl-C stops with status 130 and leaves no half-written file (every output is
written atomically by :mod:`hopper_mj.io`).

Longer than 500 lines on purpose: one parser and one short handler per subcommand (fourteen),
side by side so that options and their help stay consistent; the work is in the layers below.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
DEFAULT_OUT = Path("renders")
MAX_SWEEP_POINTS = 10**6  # a sweep's grid, checked before it is built
REGENERATES = ("OUT belongs to this command: each run overwrites the files it wrote there "
               "before (the same inputs give the same files).")


class CliError(Exception):
    """Bad input found by the command line itself (printed as one line, exit 2)."""


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Every option's default in its --help: "(default: X)" appended, "(default: none)" for
    an unset one, unless the help text already says its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (not action.option_strings or action.required or "default" in text.lower()
                or action.default is argparse.SUPPRESS):
            return text
        if action.default is None:
            return f"{text} (default: none)"
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    """argparse's errors as one line too (with where to read the usage), exit 2; every
    subcommand's --help shows the defaults (:class:`_HelpFormatter`)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _workers(text: str) -> int:
    """--workers: a whole number of processes >= 1 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number >= 1")
    return value


# --------------------------------------------------------------------------- helpers
def _out_dir(path: str | Path) -> Path:
    if not str(path):  # Path("") would be the current directory
        raise CliError("--out '' is empty; give a directory (. for the current one)")
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(f"--out {str(out)!r} cannot be created: {exc.strerror}") from None
    probe = out / ".hopper-mj-write-test"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise CliError(f"--out {str(out)!r} is not writable: {exc.strerror}") from None
    return out


def _file_name(name: str) -> str:
    """--name: a plain file name, so outputs land in --out and nowhere else."""
    if name in ("", ".", "..") or Path(name).name != name:
        raise CliError(f"--name {name!r} must be a plain file name without a directory, "
                       "e.g. run")
    return name


def _check_outputs(paths: Sequence[Path], args: argparse.Namespace) -> None:
    """Pre-flight, before any work: refuse to overwrite an output unless --force, and
    refuse always to write onto another output's sidecar."""
    from hopper_mj import io

    io.check_outputs(paths, overwrite=args.force, hint="pass --force to overwrite it")


def _print_metrics(title: str, metrics: dict[str, Any]) -> None:
    print(title)
    for key, value in metrics.items():
        if isinstance(value, float):
            print(f"  {key:<24} {value:.4g}")
        elif isinstance(value, (int, str)):
            print(f"  {key:<24} {value}")


# --------------------------------------------------------------------------- commands
def cmd_paper_check(args: argparse.Namespace) -> int:
    from hopper_core import estimates as physics

    print(physics.paper_report())
    return 0


def _reduced_params(args: argparse.Namespace):
    import dataclasses

    import reduced
    from hopper_mj import config

    names = [f.name for f in dataclasses.fields(reduced.ReducedParams)]
    values: dict[str, Any] = {}
    if args.config is not None:  # --config "" is an error, not no config
        values.update(config.load(args.config, allowed=names + ["model"]))
        values.pop("model", None)
    values.update(config.parse_assignments(args.set or [], allowed=names))
    return reduced.ReducedParams(**values)


def cmd_reduced(args: argparse.Namespace) -> int:
    import reduced
    from hopper_mj import io

    params = _reduced_params(args)
    path = None
    if args.out:
        path = _out_dir(args.out) / f"{_file_name(args.name)}.npz"
        _check_outputs([path, io.sidecar_path(path)], args)
    traj = reduced.simulate(params, periods=args.periods, dtau=args.dtau, method=args.method,
                            progress=args.method == "events" and sys.stderr.isatty())
    metrics = traj.metrics()
    _print_metrics(f"reduced model ({args.method}, {args.periods} periods):", metrics)
    if path is not None:
        arrays = {
            k: getattr(traj, k) for k in ("tau", "x", "z", "vx", "vz", "touchdowns", "takeoffs")
        }
        meta = {
            "params": params,
            "periods": args.periods,
            "dtau": args.dtau,
            "method": args.method,
            "metrics": metrics,
        }
        io.save_npz(path, arrays, meta)
        print(f"wrote {path} (+ {io.sidecar_path(path).name})")
    return 0


def cmd_figures(args: argparse.Namespace) -> int:
    from reduced import figures

    out = _out_dir(Path(args.out) / "reduced")
    for path in figures.write_all(out):
        print(f"wrote {path}")
    return 0



def _simulate_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    """simulate() keywords from --config, then the named flags, then --set (last wins)."""
    from hopper_mj import config
    from hopper_mj.engine.runner import SIMULATE_KEYS

    values: dict[str, Any] = {}
    if getattr(args, "config", None) is not None:  # --config "" is an error, not no config
        values.update(config.load(args.config, allowed=SIMULATE_KEYS))
    for key in ("substrate", "voltage_v", "frequency_hz", "bed", "duration_s", "seed",
                "sample_hz", "joint"):
        value = getattr(args, key, None)
        if value is not None:
            values[key] = value
    values.update(config.parse_assignments(getattr(args, "set", None) or [],
                                           allowed=SIMULATE_KEYS))
    return values


def cmd_run(args: argparse.Namespace) -> int:
    out = _out_dir(args.out)
    name = _file_name(args.name)
    values = _simulate_kwargs(args)
    from hopper_mj.experiments.runs import output_paths, run_and_save

    paths = output_paths(out, name)
    _check_outputs(paths, args)
    traj, metrics = run_and_save(values, out, name)
    _print_metrics(f"MuJoCo hopper ({traj.params.substrate}, "
                   f"{metrics['frequency_hz']:.4g} Hz):", metrics)
    print(f"wrote {', '.join(str(p) for p in paths)}")
    return 0


def _load_trajectory(path: str):
    from hopper_mj.engine.trajectory import Trajectory

    if not Path(path).is_file():
        raise CliError(f"trajectory {path!r} does not exist (write one with hopper-mj run)")
    return Trajectory.load(path)


def _check_render_out(kind: str, out: Path) -> None:
    """--out must be a file of the kind rendered, so a render never replaces, say, a .npz."""
    from hopper_mj.render.exposure import EXPOSURE_SUFFIXES
    from hopper_mj.render.videos import VIDEO_SUFFIXES

    suffixes = tuple(VIDEO_SUFFIXES) if kind == "video" else EXPOSURE_SUFFIXES
    if out.suffix.lower() not in suffixes:
        raise CliError(f"--out {str(out)!r} must end in {' or '.join(suffixes)} for {kind}")


def cmd_render(args: argparse.Namespace) -> int:
    from hopper_mj import io, render

    out = Path(args.out)
    _check_render_out(args.kind, out)
    _check_outputs([out, io.sidecar_path(out)], args)
    traj = _load_trajectory(args.trajectory)
    _out_dir(out.parent)
    view = _render_view_options(args)
    if args.kind == "video":
        render.video(traj, args.out, fps=args.fps, slowmo=args.slowmo, width=args.width,
                     height=args.height, overlay=not args.no_overlay, **view)
    else:
        render.long_exposure(traj, args.out, exposure_s=args.exposure_s, width=args.width,
                             height=args.height, **view)
    print(f"wrote {args.out} ({render.gl_backend()})")
    return 0


# The field, centre and camera of a render: (option, dest, kinds it applies to, help).
RENDER_VIEW_OPTIONS = (
    ("--field-width-m", "field_width_m", ("video", "long-exposure"),
     "width of x the frame shows [m] (default: video 0.08, long-exposure 0.05)"),
    ("--start-s", "start_s", ("video", "long-exposure"),
     "where the clip or exposure starts in the trajectory [s] (default: its start)"),
    ("--duration-s", "duration_s", ("video",),
     "length of the clip [s] (default: the rest of the trajectory)"),
    ("--camera", "camera", ("video",),
     "side (follows the platform along x) or side_fixed (stays at the clip's mean x) "
     "(default: side)"),
    ("--elevation-deg", "elevation_deg", ("video",),
     "the side camera's elevation [deg] (default: 8)"),
    ("--center-x-m", "center_x_m", ("long-exposure",),
     "x the fixed camera is centred on [m] (default: the LED's at mid-exposure)"),
    ("--center-z-m", "center_z_m", ("long-exposure",),
     "height the camera is centred on [m] (default: the trail inside the field, with the "
     "bed and ruler where they fit)"),
    ("--ambient", "ambient", ("long-exposure",),
     "room light, 0 (a dark room) to 1 (default: 0)"),
)


def _add_render_view_options(p: argparse.ArgumentParser) -> None:
    for flag, dest, _, text in RENDER_VIEW_OPTIONS:
        kind = str if dest == "camera" else float
        p.add_argument(flag, dest=dest, type=kind, default=None, help=text)
    p.add_argument("--no-ruler", action="store_true", help="no 3D ruler in the scene")
    p.add_argument("--no-scale-bar", action="store_true",
                   help="no scale bar on a long exposure")


def _render_view_options(args: argparse.Namespace) -> dict[str, Any]:
    """The keywords of render.video / long_exposure given on the command line; CliError for
    one that does not apply to the kind."""
    out: dict[str, Any] = {}
    for flag, dest, kinds, _ in RENDER_VIEW_OPTIONS:
        value = getattr(args, dest)
        if value is None:
            continue
        if args.kind not in kinds:
            raise CliError(f"{flag} applies to {' and '.join(kinds)}, not {args.kind}")
        out[dest] = value
    if args.no_ruler:
        out["ruler"] = False
    if args.no_scale_bar:
        if args.kind != "long-exposure":
            raise CliError(f"--no-scale-bar applies to long-exposure, not {args.kind}")
        out["scale_bar"] = False
    return out


def _parse_axis(text: str) -> tuple[str, list[Any]]:
    """``gamma=2:80:5`` (start:stop:count, linear) or ``substrate=poppy,millet`` (a list)."""
    import numpy as np

    from hopper_mj import config

    key, sep, spec = text.partition("=")
    if not sep or not key or not spec:
        raise CliError(f"--axis {text!r} is not KEY=START:STOP:COUNT or KEY=V1,V2,...")
    key = key.strip().replace("-", "_")
    if ":" in spec and spec.count(":") != 2:
        raise CliError(f"--axis {text!r} is not KEY=START:STOP:COUNT or KEY=V1,V2,...")
    if spec.count(":") == 2:
        lo, hi, n = spec.split(":")
        try:
            start, stop, count = float(lo), float(hi), int(n)
        except ValueError:
            raise CliError(f"--axis {text!r}: START and STOP must be numbers, COUNT an "
                           "integer >= 1") from None
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise CliError(f"--axis {text!r}: START and STOP must be finite numbers")
        if not 1 <= count <= MAX_SWEEP_POINTS:
            raise CliError(f"--axis {text!r}: COUNT must be in [1, {MAX_SWEEP_POINTS}]")
        return key, [float(v) for v in np.linspace(start, stop, count)]
    values = [v.strip() for v in spec.split(",")]
    if "" in values:
        raise CliError(f"--axis {text!r}: value {values.index('') + 1} is empty")
    return key, [config.parse_value(v) for v in values]


def _check_grid(axes: dict[str, list[Any]]) -> None:
    """A sweep's grid, before it is built: at most MAX_SWEEP_POINTS points."""
    total = math.prod(len(v) for v in axes.values())
    if total > MAX_SWEEP_POINTS:
        raise CliError(f"--axis: the grid has {total} points ("
                       f"{' x '.join(str(len(v)) for v in axes.values())}), above the "
                       f"{MAX_SWEEP_POINTS} a sweep may have")


def _check_points(model: str, points: list[dict[str, Any]]) -> None:
    """Every point of a sweep, checked before anything runs or is stored (CliError naming
    the point): its parameters, run options, bed files, and the 2D scheme's drag step."""
    import reduced
    from hopper_mj.engine.runner import check_run_options, split_kwargs
    from hopper_mj.physics.bed import load_elevation_file
    from hopper_mj.physics.params import HopperParams
    from reduced.scheme import DTAU_PAPER, check_drag_step, check_steps

    if model == "reduced":  # --periods, at the dtau of experiments.sweep.reduced_point
        check_steps(points[0]["periods"], DTAU_PAPER)
    bed_files: set[tuple[str, float | None]] = set()  # the ones read
    for point in points:
        try:
            if model == "reduced":
                p = reduced.ReducedParams(**{k: v for k, v in point.items() if k != "periods"})
                check_drag_step([p], DTAU_PAPER)
            else:
                fields, run = split_kwargs(point)
                params = HopperParams(**fields)
                check_run_options(params, **run)
                bed_file = params.bed_file
                if bed_file is not None and (bed_file, params.bed_file_height_m) not in bed_files:
                    load_elevation_file(bed_file, height_m=params.bed_file_height_m)  # as built
                    bed_files.add((bed_file, params.bed_file_height_m))
        except ValueError as exc:
            raise CliError(f"--axis point {point}: {exc}") from None


def cmd_sweep(args: argparse.Namespace) -> int:
    import dataclasses

    from hopper_mj.engine.runner import SIMULATE_KEYS
    from hopper_mj.experiments import sweep

    axes: dict[str, list[Any]] = {}
    for text in args.axis:
        key, values = _parse_axis(text)
        if key in axes:  # a dict would silently keep the last
            raise CliError(f"--axis {text!r}: {key!r} already has an --axis; give each "
                           "parameter one --axis")
        axes[key] = values
    if args.model == "reduced":
        import reduced

        allowed = [f.name for f in dataclasses.fields(reduced.ReducedParams)]
        fn = sweep.reduced_point
        fixed = {"periods": args.periods}
    else:
        allowed = list(SIMULATE_KEYS)
        fn = sweep.mujoco_batch  # threads through mujoco.rollout (hopper_mj.engine.batch)
        fixed = {}
    for key in axes:
        if key not in allowed:
            raise CliError(f"--axis {key!r} is not a parameter of the {args.model} model; "
                           f"allowed: {', '.join(sorted(allowed))}")
    _check_grid(axes)
    base = _sweep_fixed(args, allowed, axes)  # --config, --set, --duration-s
    points = [{**base, **p, **fixed} for p in sweep.grid(**axes)]
    _check_points(args.model, points)
    store = _out_dir(args.store)
    res = sweep.run_sweep(fn, points, store, max_workers=args.workers,
                          description=f"{args.model} sweep")
    print(f"{len(res.rows)} points ({res.computed} computed, {res.reused} reused, "
          f"{res.failed} failed); table: {res.table_path}")
    if res.retried:
        print(f"{res.retried} point(s) that had failed before were retried")
    for path in sweep.standard_figures(res, list(axes)):
        print(f"wrote {path}")
    return 0 if res.failed == 0 else 1



def _add_sweep_run_options(p: argparse.ArgumentParser) -> None:
    """--config, --set and --duration-s of ``hopper-mj sweep``: the values every point
    shares, as ``hopper-mj run`` takes them."""
    p.add_argument("--config", help="TOML file or shipped name (e.g. poppy_5v5) of values every "
                   "point shares; an --axis overrides its key")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="a value every point shares, e.g. --set alpha_x=0.3 (repeatable; "
                   "after --config; a key may not also be an --axis; default: none)")
    p.add_argument("--duration-s", type=float, metavar="S",
                   help="simulated time of every --model mujoco point [s] (default: "
                   "--config's value, else the model's default)")


def _sweep_fixed(args: argparse.Namespace, allowed: Sequence[str],
                 axes: dict[str, list[Any]]) -> dict[str, Any]:
    """The values every point of a sweep shares: --config, then --set, then --duration-s."""
    from hopper_mj import config

    values: dict[str, Any] = {}
    if args.config is not None:  # --config "" is an error, not no config
        values.update(config.load(args.config, allowed=[*allowed, "model"]))
        named = values.pop("model", args.model)
        if named != args.model:
            raise CliError(f"--config {args.config!r} is a config of the {named} model, "
                           f"not of --model {args.model}")
    given = config.parse_assignments(args.set or [], allowed=allowed)
    if args.duration_s is not None:
        if args.model != "mujoco":
            raise CliError(f"--duration-s {args.duration_s:g} applies to --model mujoco; "
                           "the reduced model runs --periods")
        given["duration_s"] = args.duration_s
    both = sorted(set(given) & set(axes))
    if both:
        raise CliError(f"{', '.join(both)} given by both --axis and --set/--duration-s; "
                       "give each parameter once")
    return {**values, **given}


def cmd_demo(args: argparse.Namespace) -> int:
    """The README's main job (:mod:`hopper_mj.experiments.demo`)."""
    from hopper_mj.experiments.demo import run_demo
    from hopper_mj.render.backend import check_mujoco_gl

    if not args.no_render:
        check_mujoco_gl()  # a MUJOCO_GL that cannot render fails now, not after the runs
    error = run_demo(_out_dir(args.out), duration_s=args.duration_s, seed=args.seed,
                     render_outputs=not args.no_render)
    if error:
        print(f"hopper-mj demo: rendering failed, the simulations above are complete: "
              f"{error}", file=sys.stderr)
        return 1
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from hopper_mj.experiments import crosscheck as compare

    out = _out_dir(args.out)
    path = compare.write_report(out, quick=args.quick, workers=args.workers)
    print(f"wrote {path}")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from hopper_mj.experiments import validation

    command = "hopper-mj validate" + (" --quick" if args.quick else "")
    path = validation.write_scorecard(_out_dir(args.out), quick=args.quick, force=args.force,
                                      command=command)
    print(f"wrote {path}")
    return 0


def cmd_studies(args: argparse.Namespace) -> int:
    from hopper_mj.experiments import studies

    out = _out_dir(args.out)
    path = studies.write_all(out, quick=args.quick, max_workers=args.workers)
    print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(  # subparsers inherit the class
        prog="hopper-mj",
        description="Vibration-driven hoppers on granular media: the paper's 2D reduced "
        "model and a MuJoCo 3D model with aerodynamic suction.",
    )
    from hopper_mj import __version__

    parser.add_argument("--version", action="version", version=f"hopper-mj {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser(
        "paper-check",
        help="recompute every estimate of the paper (Secs. 2-3)",
        description="Recompute every derived number of the paper's Secs. 2-3 "
        "from its Tables 1 and 2 and print it beside the paper's value.",
    )
    p.set_defaults(func=cmd_paper_check)

    p = sub.add_parser(
        "reduced",
        help="run the paper's 2D reduced model",
        description="Run the 2D reduced model (dimensionless: lengths in A, "
        "time in 1/omega, velocities in A omega).",
    )
    p.add_argument("--config", help="TOML file (or shipped name) of ReducedParams fields")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a parameter, e.g. --set gamma=50 --set alpha_z=2 "
        "(gamma, alpha_z, alpha_x, h_m [A], mu_s, phi0 [rad], cutoff, z0 [A], "
        "vx0, vz0 [A omega])",
    )
    p.add_argument("--periods", type=float, default=25.0, help="motor periods to integrate")
    p.add_argument("--dtau", type=float, default=0.01, help="time step in 1/omega")
    p.add_argument(
        "--method",
        choices=("paper", "events"),
        default="paper",
        help="the paper's first-order scheme or the event-located reference",
    )
    p.add_argument("--out", help="directory for the trajectory (NAME.npz + NAME.npz.json)")
    p.add_argument("--name", default="reduced_trajectory", help="file stem of the trajectory")
    _add_force_option(p)
    p.set_defaults(func=cmd_reduced)

    p = sub.add_parser(
        "figures",
        help="the paper's model figures and beyond (reduced model)",
        description="Write Fig. traj3, Fig. v_gam, Fig. v_az, bifurcation "
        "diagrams and a speed map under OUT/reduced/. " + REGENERATES,
    )
    p.add_argument("--out", default=str(DEFAULT_OUT), help="output directory (default renders)")
    p.set_defaults(func=cmd_figures)


    p = sub.add_parser("run", help="run the MuJoCo 3D model and save the trajectory",
                       description="Simulate the 3D hopper (SI units) and write OUT/NAME.npz "
                       "with its JSON sidecar NAME.npz.json, the effective config NAME.toml "
                       "and NAME_metrics.json. Existing outputs are kept unless --force.")
    _add_simulation_options(p)
    p.add_argument("--out", default=str(DEFAULT_OUT), help="output directory")
    p.add_argument("--name", default="run", help="file stem of the outputs")
    _add_force_option(p)
    p.set_defaults(func=cmd_run)

    _add_view_parser(sub)  # right after run: the same model, watched

    p = sub.add_parser("render", help="render a saved trajectory: video or long exposure",
                       description="Render a trajectory written by 'hopper-mj run' "
                       "off-screen (EGL, else OSMesa; MUJOCO_GL overrides) to OUT with its "
                       "JSON sidecar OUT.json. An existing OUT is kept unless --force.")
    p.add_argument("kind", choices=("video", "long-exposure"))
    p.add_argument("trajectory", help="the .npz written by hopper-mj run")
    p.add_argument("--out", required=True, help="output file (.mp4/.gif or .png)")
    p.add_argument("--fps", type=float, default=30.0, help="video frames per second [1/s]")
    p.add_argument("--slowmo", type=float, default=1.0,
                   help="slow-motion factor (33.3: a 1000 frame/s camera played at 30)")
    p.add_argument("--width", type=int, default=640, help="image width [px]")
    p.add_argument("--height", type=int, default=360, help="image height [px]")
    p.add_argument("--exposure-s", type=float, default=2.0, help="exposure time [s]")
    p.add_argument("--no-overlay", action="store_true", help="no time/speed/height text")
    _add_render_view_options(p)
    _add_force_option(p)
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("sweep", help="resumable parameter sweep of either model",
                       description="Sweep any parameters of either model on local processes; "
                       "each point is stored as it finishes, so an interrupted sweep "
                       "resumes where it stopped (failed points are retried). A store holds "
                       "one sweep; each run overwrites its table and figures.")
    p.add_argument("--model", choices=("reduced", "mujoco"), default="reduced",
                   help="the paper's 2D reduced model or the MuJoCo 3D model")
    p.add_argument("--axis", action="append", required=True, metavar="KEY=SPEC",
                   help="an axis: KEY=START:STOP:COUNT or KEY=V1,V2,... (repeat for a grid)")
    p.add_argument("--periods", type=float, default=200.0,
                   help="motor periods per reduced-model point")
    p.add_argument("--store", default=str(DEFAULT_OUT / "sweep"), help="sweep directory")
    p.add_argument("--workers", type=_workers, default=None,
                   help="local processes (default: cores)")
    _add_sweep_run_options(p)
    p.set_defaults(func=cmd_sweep)


    p = sub.add_parser("demo", help="the main job: poppy seeds at 5.5 V, rendered, vs 2D",
                       description="Run the mechanism on poppy seeds at 5.5 V (285 Hz) for "
                       "2 s on the plane bed (and a heightfield bed where available), write "
                       "videos (real time and 1000 frame/s slow motion), a 2 s long-exposure "
                       "LED photograph, the x-z path beside the reduced 2D model's, and print "
                       "a summary (speed in cm/s and A omega, hop height, gait period). "
                       + REGENERATES)
    p.add_argument("--out", default=str(DEFAULT_OUT / "demo"), help="output directory")
    p.add_argument("--duration-s", type=float, default=2.0, help="simulated time [s]")
    p.add_argument("--seed", type=int, default=0, help="random seed")
    p.add_argument("--no-render", action="store_true", help="simulate and compare only")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("compare", help="cross-check the 3D model against the 2D model",
                       description="Run the planar MuJoCo model and the reduced model on a "
                       "(Gamma, alpha_z, alpha_x) grid (resumable), plus the free-joint 3D "
                       "comparison, and write OUT/crosscheck.md with its figures. "
                       + REGENERATES)
    _add_report_options(p, "crosscheck", "a small smoke version of the grid")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("studies", help="the 3D studies on heightfield beds",
                       description="Grain size (plane vs heightfield, both contact "
                       "representations), platform size and motor placement, and slopes, "
                       "3 seeds each (resumable sweeps), and OUT/README.md with the figures. "
                       "docs/studies is made this way. " + REGENERATES)
    _add_report_options(p, "studies", "one seed, short runs (a smoke test)")
    p.set_defaults(func=cmd_studies)

    p = sub.add_parser("validate", help="the paper's observations O1-O10 on the default model",
                       description="Run every configuration the paper's observations need "
                       "(free joint, default parameters, 2 s; the 2D model beside) and write "
                       "OUT/validation.md with a JSON sidecar: one row per observation, and "
                       "the scorecard at the ends of the bed's plausible stiffness and across "
                       "the fitted alpha_x's range (not with --quick). docs/validation.md is "
                       "made with --out docs.")
    p.add_argument("--out", default=str(DEFAULT_OUT / "validation"), help="output directory")
    p.add_argument("--quick", action="store_true",
                   help="0.6 s runs and the default stiffness only (a smoke test)")
    _add_force_option(p)
    p.set_defaults(func=cmd_validate)
    return parser


def _add_force_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--force", action="store_true",
                   help="overwrite existing outputs of the same names")


def _add_report_options(p: argparse.ArgumentParser, out_name: str, quick_help: str) -> None:
    """--out (default renders/OUT_NAME), --quick and --workers of the report commands."""
    p.add_argument("--out", default=str(DEFAULT_OUT / out_name), help="output directory")
    p.add_argument("--quick", action="store_true", help=quick_help)
    p.add_argument("--workers", type=_workers, default=None,
                   help="local processes (default: cores)")


FROM_CONFIG = "(default: --config's value, else the model's default)"


def _add_simulation_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", help="TOML file or shipped name (e.g. poppy_5v5)")
    from hopper_core.paper import SUBSTRATES

    p.add_argument("--substrate", help=f"{', '.join(SUBSTRATES)} {FROM_CONFIG}")
    p.add_argument("--voltage-v", type=float,
                   help=f"motor voltage [V], 3-5.5 (paper's table) {FROM_CONFIG}")
    p.add_argument("--frequency-hz", type=float,
                   help=f"motor frequency [Hz] (instead of volts) {FROM_CONFIG}")
    p.add_argument("--bed", help=f"bed kind (plane, or a heightfield kind) {FROM_CONFIG}")
    p.add_argument("--joint", help=f"free (6 dof) or planar (x, z only) {FROM_CONFIG}")
    p.add_argument("--duration-s", type=float, help=f"simulated time [s] {FROM_CONFIG}")
    p.add_argument("--seed", type=int, help=f"random seed (initial jitter, beds) {FROM_CONFIG}")
    p.add_argument("--sample-hz", type=float, help=f"recording rate [1/s] {FROM_CONFIG}")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="any other model parameter, e.g. --set alpha_x=0.3 --set mu=0.7 "
                   "(repeatable; default: none)")


# --------------------------------------------------------------------------- view
def cmd_view(args: argparse.Namespace) -> int:
    """The interactive viewer (:mod:`hopper_mj.viewer`)."""
    from hopper_mj.engine.runner import split_kwargs
    from hopper_mj.physics.params import HopperParams
    from hopper_mj.viewer import check_display, view

    check_display()  # before building anything
    values = _simulate_kwargs(args)
    values.pop("duration_s", None)  # a config's run length: the window runs until closed
    values.pop("sample_hz", None)  # nothing is recorded
    fields, run = split_kwargs(values)
    summary = view(HopperParams(**fields), seed=run.get("seed", 0),
                   slow_motion=args.slow_motion, duration_s=args.view_duration_s,
                   show_ui=not args.no_ui)
    print(f"viewed {summary.simulated_s:.4g} s of simulated time in {summary.wall_s:.3g} s "
          f"of wall time ({summary.real_time_factor:.3g} x real time, {summary.steps} steps, "
          f"{summary.frames} frames, {summary.resets} reset(s))")
    return 0


def _positive(text: str) -> float:
    """A finite number > 0 (argparse type)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number > 0")
    return value


def _add_view_parser(sub: Any) -> None:
    p = sub.add_parser(
        "view", help="watch the 3D model in MuJoCo's interactive viewer",
        description="Open MuJoCo's viewer (mujoco.viewer.launch_passive) on the 3D model "
        "with its suction and rotor drive, stepping it in real time (or slowed down: "
        "--slow-motion), the camera following the platform; the viewer's Reset restarts "
        "from the start keyframe. Needs a display: on a headless machine, xvfb-run -a "
        "hopper-mj view.")
    p.add_argument("--config", help="TOML file or shipped name (e.g. poppy_5v5); its "
                   "duration_s and sample_hz are ignored")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="any model parameter, e.g. --set drive=dc --set substrate=millet "
                   "(repeatable; default: none)")
    p.add_argument("--seed", type=int, help=f"random seed (initial jitter, beds) {FROM_CONFIG}")
    p.add_argument("--slow-motion", type=_positive, default=1.0, metavar="X",
                   help="simulated time runs X times slower than real time")
    p.add_argument("--duration-s", dest="view_duration_s", type=_positive, default=None,
                   metavar="S", help="close after this much simulated time [s] (default: when the "
                   "window is closed)")
    p.add_argument("--no-ui", action="store_true", help="hide the viewer's side panels")
    p.set_defaults(func=cmd_view)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)

    def one_line_warning(message: Warning | str, category: type[Warning], filename: str,
                         lineno: int, file: TextIO | None = None, line: str | None = None
                         ) -> None:
        print(f"hopper-mj {args.command}: warning: {_one_line(Warning(message))}",
              file=sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.showwarning = one_line_warning
            return args.func(args)
    except KeyboardInterrupt:
        print(
            f"hopper-mj {args.command}: interrupted; finished outputs are complete, "
            "nothing half-written was left",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except (CliError, ValueError, OSError) as exc:  # OSError: a file that cannot be written
        print(f"hopper-mj {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # typed domain errors: one line, not a traceback
        from hopper_mj.errors import HopperError

        if isinstance(exc, HopperError):
            print(f"hopper-mj {args.command}: {type(exc).__name__}: {_one_line(exc)}",
                  file=sys.stderr)
            return 1
        raise


def _one_line(exc: BaseException) -> str:
    """An error's message on one line, even where it has several (MuJoCo's compiler's, the
    GL back-ends' report)."""
    text = ""
    for line in filter(None, (ln.strip() for ln in str(exc).splitlines())):
        text += line if not text else (" " if text.endswith(":") else "; ") + line
    return text


if __name__ == "__main__":
    sys.exit(main())
