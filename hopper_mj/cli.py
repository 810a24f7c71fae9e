"""The ``hopper-mj`` command: every job of the project from a terminal.

Each subcommand has ``--help``. Bad input is one line on stderr and exit status 2, never a
traceback; Ctrl-C stops with status 130 and leaves no half-written file (every output is
written atomically by :mod:`hopper_mj.io`).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
DEFAULT_OUT = Path("renders")


class CliError(Exception):
    """Bad input found by the command line itself (printed as one line, exit 2)."""


# --------------------------------------------------------------------------- helpers
def _out_dir(path: str | Path) -> Path:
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


def _print_metrics(title: str, metrics: dict[str, Any]) -> None:
    print(title)
    for key, value in metrics.items():
        if isinstance(value, float):
            print(f"  {key:<24} {value:.4g}")
        elif isinstance(value, (int, str)):
            print(f"  {key:<24} {value}")


# --------------------------------------------------------------------------- commands
def cmd_paper_check(args: argparse.Namespace) -> int:
    from reduced import physics

    print(physics.paper_report())
    return 0


def _reduced_params(args: argparse.Namespace):
    import dataclasses

    import reduced
    from hopper_mj import config

    names = [f.name for f in dataclasses.fields(reduced.ReducedParams)]
    values: dict[str, Any] = {}
    if args.config:
        values.update(config.load(args.config, allowed=names + ["model"]))
        values.pop("model", None)
    values.update(config.parse_assignments(args.set or [], allowed=names))
    return reduced.ReducedParams(**values)


def cmd_reduced(args: argparse.Namespace) -> int:
    import reduced
    from hopper_mj import io

    params = _reduced_params(args)
    traj = reduced.simulate(params, periods=args.periods, dtau=args.dtau, method=args.method)
    metrics = reduced.metrics(traj)
    _print_metrics(f"reduced model ({args.method}, {args.periods} periods):", metrics)
    if args.out:
        out = _out_dir(args.out)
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
        path = io.save_npz(out / "reduced_trajectory.npz", arrays, meta)
        print(f"wrote {path}")
    return 0


def cmd_figures(args: argparse.Namespace) -> int:
    from reduced import figures

    out = _out_dir(Path(args.out) / "reduced")
    for path in figures.write_all(out):
        print(f"wrote {path}")
    return 0


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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
    p.add_argument("--out", help="directory for the trajectory (.npz + .json)")
    p.set_defaults(func=cmd_reduced)

    p = sub.add_parser(
        "figures",
        help="the paper's model figures and beyond (reduced model)",
        description="Write Fig. traj3, Fig. v_gam, Fig. v_az, bifurcation "
        "diagrams and a speed map under OUT/reduced/.",
    )
    p.add_argument("--out", default=str(DEFAULT_OUT), help="output directory (default renders)")
    p.set_defaults(func=cmd_figures)

    for register in _EXTRA_PARSERS:
        register(sub)
    return parser


_EXTRA_PARSERS: list[Callable[[Any], None]] = []


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(
            f"hopper-mj {args.command}: interrupted; finished outputs are complete, "
            "nothing half-written was left",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except (CliError, ValueError, FileNotFoundError) as exc:
        print(f"hopper-mj {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # typed domain errors: one line, not a traceback
        from hopper_mj.errors import HopperError

        if isinstance(exc, HopperError):
            print(f"hopper-mj {args.command}: {type(exc).__name__}: {exc}", file=sys.stderr)
            return 1
        raise


if __name__ == "__main__":
    sys.exit(main())
