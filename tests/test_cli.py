"""The hopper-mj command: bad input is one clear line and exit 2, never a traceback."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib

import pytest

from hopper_mj.cli import main


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hopper_mj.cli", *args], capture_output=True,
                          text=True, timeout=300)


def one_line_error(res: subprocess.CompletedProcess, *needles: str) -> None:
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 or lines[0].startswith("usage:"), res.stderr
    for needle in needles:
        assert needle in res.stderr, res.stderr


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (["run", "--voltage-v", "9"], ["voltage_v=9", "[3.0, 5.5]"]),
        (["run", "--voltage-v", "abc"], ["--voltage-v", "invalid float"]),
        (["run", "--set", "mu=abc"], ["mu=", "abc"]),
        (["run", "--substrate", "sand"], ["substrate='sand'", "poppy"]),
        (["run", "--set", "colour=red"], ["unknown key 'colour'"]),
        (["run", "--config", "no_such_config"], ["neither a file nor a shipped config"]),
        (["run", "--out", "/proc/hopper-mj-test"], ["--out", "cannot be created"]),
        (["render", "video", "missing.npz", "--out", "x.mp4"], ["missing.npz", "does not exist"]),
        (["reduced", "--set", "gamma=-1"], ["gamma=-1", "valid range"]),
        (["reduced", "--set", "alpha_z=nan"], ["alpha_z=nan", "not finite"]),
        (["sweep", "--axis", "gamma=1:2"], ["--axis", "KEY=START:STOP:COUNT"]),
        (["sweep", "--axis", "gravity=1,2"], ["'gravity' is not a parameter"]),
        (["sweep", "--axis", "gamma=1:x:3"], ["START and STOP must be numbers"]),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, needles, tmp_path):
    if "--out" not in args and args[0] == "run":
        args = [*args, "--out", str(tmp_path)]
    one_line_error(cli(*args), *needles)


def test_unknown_config_key_named(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('substrate = "poppy"\nvoltage = 5.5\n')
    res = cli("run", "--config", str(cfg), "--out", str(tmp_path))
    one_line_error(res, "unknown key 'voltage'")


def test_unwritable_output_directory(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    one_line_error(cli("run", "--out", str(blocker / "sub")), "--out", "cannot be created")


def test_every_subcommand_has_help(capsys):
    for sub in ("run", "reduced", "render", "sweep", "figures", "paper-check", "demo",
                "compare", "studies"):
        with pytest.raises(SystemExit) as exc:
            main([sub, "--help"])
        assert exc.value.code == 0
        assert "usage: hopper-mj " + sub in capsys.readouterr().out


def test_run_writes_trajectory_sidecar_and_rerunnable_config(tmp_path, capsys):
    assert main(["run", "--duration-s", "0.02", "--out", str(tmp_path), "--name", "a"]) == 0
    for suffix in (".npz", ".npz.json", ".toml", "_metrics.json"):
        assert (tmp_path / f"a{suffix}").is_file()
    side = json.loads((tmp_path / "a.npz.json").read_text())
    assert "mujoco" in side["provenance"]
    cfg = tomllib.loads((tmp_path / "a.toml").read_text())
    assert cfg["substrate"] == "poppy" and cfg["duration_s"] == 0.02 and cfg["seed"] == 0
    # the effective config reruns to the same trajectory
    assert main(["run", "--config", str(tmp_path / "a.toml"), "--out", str(tmp_path),
                 "--name", "b"]) == 0
    a = json.loads((tmp_path / "a_metrics.json").read_text())["metrics"]
    b = json.loads((tmp_path / "b_metrics.json").read_text())["metrics"]
    assert a == b


def test_reduced_and_paper_check(tmp_path, capsys):
    assert main(["reduced", "--set", "gamma=20", "--periods", "12", "--out", str(tmp_path)]) == 0
    assert "speed_a_omega" in capsys.readouterr().out
    assert (tmp_path / "reduced_trajectory.npz").is_file()
    assert (tmp_path / "reduced_trajectory.npz.json").is_file()
    assert main(["paper-check"]) == 0
    assert "Gamma at 285 Hz" in capsys.readouterr().out


def test_sweep_resumes(tmp_path, capsys):
    args = ["sweep", "--axis", "gamma=5,20", "--periods", "15", "--store", str(tmp_path),
            "--workers", "1"]
    assert main(args) == 0
    assert "2 computed, 0 reused" in capsys.readouterr().out
    assert main(args) == 0
    assert "0 computed, 2 reused" in capsys.readouterr().out
    assert (tmp_path / "table.csv").is_file() and (tmp_path / "bifurcation_gamma.png").is_file()


def test_ctrl_c_stops_cleanly_leaving_no_half_written_file(tmp_path):
    import signal
    import time

    # A shell's background job inherits SIGINT ignored (so Python never raises
    # KeyboardInterrupt); the child gets the default disposition whatever launched the tests.
    proc = subprocess.Popen([sys.executable, "-m", "hopper_mj.cli", "run", "--duration-s", "60",
                             "--out", str(tmp_path), "--name", "long"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(4.0)  # well into the stepping
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # nothing written, nothing half-written
