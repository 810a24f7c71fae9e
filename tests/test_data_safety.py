"""Data that is lost or damaged: sidecars of their own, no silent overwrite, sweep stores that
hold one sweep, concurrent sweeps, workers that die with their sweep, identical tables,
retried failures, repeated axes."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from hopper_mj import io
from hopper_mj.cli import main
from hopper_mj.engine.trajectory import Trajectory
from hopper_mj.errors import SweepStoreConflict
from hopper_mj.experiments.sweep import grid, point_key, run_sweep

REPO = Path(__file__).resolve().parents[1]

POINTS = textwrap.dedent(
    """
    import math, os, time
    from pathlib import Path
    CALLS = []
    def square(a):
        CALLS.append(a)
        return {"square": a * a}
    def logged(a, log, delay_s):
        with open(log, "a") as f:
            f.write(f"{a} {os.getpid()}\\n")
        time.sleep(delay_s)
        return {"square": a * a}
    def sleepy(a):
        time.sleep(60)
        return {"a": a}
    def flaky(a, marker):
        if Path(marker).exists():
            raise RuntimeError(f"a={a}: marker present")
        return {"value": a}
    def shaped(a):
        return {"zeta": a, "alpha": [a, 2 * a], "nan": math.nan, "mid": {"k": a}}
    def interrupt_at(a):
        if a == 3:
            raise KeyboardInterrupt
        return {"value": a}
    """
)


@pytest.fixture()
def points(point_module):
    return point_module("safety_points", POINTS)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """One short MuJoCo run, d/r.npz, written by the CLI."""
    d = tmp_path_factory.mktemp("run")
    assert main(["run", "--duration-s", "0.05", "--out", str(d), "--name", "r"]) == 0
    return d


@pytest.fixture()
def d(run_dir, tmp_path):
    """A private copy of run_dir."""
    return Path(shutil.copytree(run_dir, tmp_path / "d"))


def _error_line(capsys, *needles: str) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err
    return err


def _snapshot(directory: Path) -> dict[str, tuple[bytes, int]]:
    return {p.relative_to(directory).as_posix(): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in directory.rglob("*") if p.is_file()}


def _boom(*args, **kwargs):
    raise AssertionError("simulated although the pre-flight should have refused")


# --------------------------------------------------------------------------- 1. sidecars
def test_each_output_has_its_own_sidecar(tmp_path):
    npz = io.save_npz(tmp_path / "r.npz", {"x": [1.0]}, {"what": "trajectory"})
    io.write_sidecar(tmp_path / "r.png", {"what": "image"})
    assert io.sidecar_path(npz) == tmp_path / "r.npz.json"
    assert json.loads((tmp_path / "r.npz.json").read_text())["what"] == "trajectory"
    assert json.loads((tmp_path / "r.png.json").read_text())["what"] == "image"
    assert not (tmp_path / "r.json").exists()
    assert io.load_npz(npz)[1]["what"] == "trajectory"


def test_render_keeps_the_trajectory_loadable(d, capsys):
    args = ["render", "long-exposure", str(d / "r.npz"), "--out", str(d / "r.png"),
            "--width", "160", "--height", "48", "--exposure-s", "0.04"]
    rc = main(args)
    if rc == 1 and "RenderBackendUnavailable" in capsys.readouterr().err:
        pytest.skip("no off-screen OpenGL here")
    assert rc == 0
    assert Trajectory.load(d / "r.npz").params.substrate == "poppy"
    assert json.loads((d / "r.png.json").read_text())["kind"] == "long_exposure"
    assert "kind" not in json.loads((d / "r.npz.json").read_text())
    assert not (d / "r.json").exists()
    before = _snapshot(d)
    capsys.readouterr()
    assert main(args) == 2  # a second render is refused ...
    _error_line(capsys, "r.png", "--force")
    assert _snapshot(d) == before
    assert main([*args, "--force"]) == 0  # ... unless forced
    assert (d / "r.png").stat().st_mtime_ns > before["r.png"][1]


def test_legacy_sidecar_read_unless_a_render_overwrote_it(tmp_path):
    npz = io.save_npz(tmp_path / "r.npz", {"x": [1.0]}, {"what": "trajectory"})
    (tmp_path / "r.npz.json").rename(tmp_path / "r.json")  # as written before
    assert io.load_npz(npz)[1]["what"] == "trajectory"
    io.write_json(tmp_path / "r.json", {"kind": "long_exposure"})  # the old clobbering
    assert io.load_npz(npz)[1] == {}


def test_reduced_figures_name_sidecars_like_io(tmp_path):
    from reduced import figures

    png = figures.fig_traj3(tmp_path, periods=5.0)
    assert io.sidecar_path(png).is_file() and not png.with_suffix(".json").exists()


@pytest.mark.parametrize("module", ["reduced.figures", "hopper_mj.experiments.showcase"])
def test_picture_scripts_take_help_and_refuse_a_file_as_their_directory(module, tmp_path,
                                                                        monkeypatch, capsys):
    """`python -m reduced.figures --help` once made a directory named '--help' and filled it."""
    import importlib

    script = importlib.import_module(module)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as done:
        script.main(["--help"])
    assert done.value.code == 0 and "out_dir" in capsys.readouterr().out
    (tmp_path / "afile").write_bytes(b"kept")
    with pytest.raises(SystemExit) as refused:
        script.main(["afile"])
    assert refused.value.code == 2 and "is a file" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
    assert (tmp_path / "afile").read_bytes() == b"kept"


def test_nothing_is_written_onto_another_outputs_sidecar(tmp_path):
    (tmp_path / "x.png").write_bytes(b"image")
    side = tmp_path / "x.png.json"
    with pytest.raises(ValueError, match="sidecar of"):
        io.check_outputs([side], overwrite=True)
    with pytest.raises(ValueError, match="sidecar of"):
        io.write_json(side, {"a": 1})
    io.check_outputs([tmp_path / "x.png", side], overwrite=True)  # its own sidecar: fine
    assert not side.exists()


def test_run_refuses_to_write_onto_a_sidecar_even_forced(tmp_path, capsys, monkeypatch):
    from hopper_mj.experiments import runs

    monkeypatch.setattr(runs, "simulate", _boom)
    (tmp_path / "x_metrics").write_bytes(b"an output")  # x_metrics.json is its sidecar
    rc = main(["run", "--duration-s", "0.05", "--out", str(tmp_path), "--name", "x", "--force"])
    assert rc == 2
    _error_line(capsys, "x_metrics.json", "sidecar of")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x_metrics"]


def test_render_refuses_an_output_of_another_kind(d, capsys, monkeypatch):
    monkeypatch.setattr(Trajectory, "load", _boom)
    before = _snapshot(d)
    for out in ("r.npz", "r.npz.json", "r.toml"):
        rc = main(["render", "long-exposure", str(d / "r.npz"), "--out", str(d / out),
                   "--force"])
        assert rc == 2
        _error_line(capsys, "--out", out, ".png")
    assert main(["render", "video", str(d / "r.npz"), "--out", str(d / "r.npz"),
                 "--force"]) == 2
    _error_line(capsys, ".mp4", ".gif")
    assert _snapshot(d) == before


# --------------------------------------------------------------------------- 2. overwrite
def test_second_run_is_refused_before_simulating(d, capsys, monkeypatch):
    from hopper_mj.experiments import runs

    before = _snapshot(d)
    args = ["run", "--duration-s", "0.05", "--out", str(d), "--name", "r"]
    with monkeypatch.context() as m:
        m.setattr(runs, "simulate", _boom)
        assert main(args) == 2
    _error_line(capsys, str(d / "r.npz"), "--force")
    assert _snapshot(d) == before
    assert main([*args, "--force"]) == 0
    for name in ("r.npz", "r.npz.json", "r.toml", "r_metrics.json"):
        assert (d / name).stat().st_mtime_ns > before[name][1]


def test_run_name_must_stay_in_out(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "--duration-s", "0.05", "--out", str(out), "--name", "../x"]) == 2
    _error_line(capsys, "--name", "'../x'")
    assert list(tmp_path.rglob("x*")) == []


def test_reduced_has_a_name_and_refuses_to_overwrite(tmp_path, capsys, monkeypatch):
    import reduced

    args = ["reduced", "--periods", "5", "--out", str(tmp_path)]
    assert main([*args, "--name", "a"]) == 0 and main(args) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert names == {"a.npz", "a.npz.json", "reduced_trajectory.npz",
                     "reduced_trajectory.npz.json"}
    before = _snapshot(tmp_path)
    capsys.readouterr()
    with monkeypatch.context() as m:
        m.setattr(reduced, "simulate", _boom)
        assert main([*args, "--name", "a"]) == 2
    _error_line(capsys, "a.npz", "--force")
    assert _snapshot(tmp_path) == before
    assert main([*args, "--name", "a", "--force"]) == 0
    assert (tmp_path / "a.npz").stat().st_mtime_ns > before["a.npz"][1]


def test_help_says_who_overwrites(capsys):
    for sub, needle in (("run", "--force"), ("reduced", "--force"), ("render", "--force"),
                        ("demo", "overwrite"), ("compare", "overwrite"),
                        ("studies", "overwrite"), ("figures", "overwrite"),
                        ("sweep", "overwrite")):
        with pytest.raises(SystemExit):
            main([sub, "--help"])
        assert needle in " ".join(capsys.readouterr().out.split()), sub


# --------------------------------------------------------------------------- 3a. one sweep
def test_a_store_holds_one_sweep(points, tmp_path):
    store = tmp_path / "s"
    run_sweep(points.square, grid(a=[1, 2]), store, max_workers=1, progress=False)
    before = _snapshot(store)
    with pytest.raises(SweepStoreConflict) as exc:
        run_sweep(points.square, grid(a=[1, 2, 3]), store, max_workers=1, progress=False)
    msg = str(exc.value)
    for needle in (str(store), "safety_points:square", "2 points", "another store",
                   "delete it"):
        assert needle in msg
    assert isinstance(exc.value, ValueError) and _snapshot(store) == before


def test_a_store_of_another_model_version_is_refused_not_reused(points, tmp_path,
                                                                 monkeypatch):
    """Stored results depend on the model's code: a store written by other code (or before
    the fingerprint was kept) is refused with a remedy, nothing in it is touched."""
    from hopper_mj.experiments import store as sweep_mod

    store = tmp_path / "s"
    run_sweep(points.square, grid(a=[1]), store, max_workers=1, progress=False)
    meta = json.loads((store / "sweep.json").read_text())
    assert meta["model_sha256"] == sweep_mod.model_fingerprint()
    before = sorted(p.read_bytes() for p in store.rglob("*") if p.is_file())
    monkeypatch.setattr(sweep_mod, "_FINGERPRINT", "0" * 20)
    with pytest.raises(SweepStoreConflict, match=r"another version of the model .*delete it"):
        run_sweep(points.square, grid(a=[1]), store, max_workers=1, progress=False)
    assert sorted(p.read_bytes() for p in store.rglob("*") if p.is_file()) == before
    legacy = {k: v for k, v in meta.items() if k != "model_sha256"}
    (store / "sweep.json").write_text(json.dumps(legacy))
    monkeypatch.setattr(sweep_mod, "_FINGERPRINT", None)
    with pytest.raises(SweepStoreConflict, match="model unrecorded"):
        run_sweep(points.square, grid(a=[1]), store, max_workers=1, progress=False)


def test_of_two_sweeps_racing_into_a_new_store_one_records_it(tmp_path):
    path = tmp_path / "sweep.json"
    assert io.create_json(path, {"function": "a"}) is True
    assert io.create_json(path, {"function": "b"}) is False
    assert json.loads(path.read_text()) == {"function": "a"}
    assert [p.name for p in tmp_path.iterdir()] == ["sweep.json"]  # no temporary left


def test_cli_sweep_into_another_sweeps_store(tmp_path, capsys):
    args = ["sweep", "--periods", "5", "--store", str(tmp_path), "--workers", "1"]
    assert main([*args, "--axis", "gamma=5,20"]) == 0
    capsys.readouterr()
    assert main([*args, "--axis", "gamma=5,30"]) == 2
    _error_line(capsys, "hopper-mj sweep: error:", str(tmp_path), "2 points", "delete it")


def test_quick_and_full_plans_have_their_own_stores(tmp_path, monkeypatch):
    from hopper_mj.experiments import studies
    from hopper_mj.experiments.crosscheck import report

    stores: list[Path] = []

    class Stop(Exception):
        pass

    def record(fn, pts, store, **kw):
        stores.append(Path(store))
        raise Stop

    for module in (studies, report):
        monkeypatch.setattr(module, "run_sweep", record)
    for quick in (True, False):
        for job in (lambda q: studies.write_all(tmp_path, quick=q),
                    lambda q: studies.platform_study(tmp_path, quick=q),
                    lambda q: studies.slope_study(tmp_path, quick=q),
                    lambda q: report.write_report(tmp_path, quick=q, progress=False)):
            with pytest.raises(Stop):
                job(quick)
    quick, full = stores[:4], stores[4:]
    assert [s.relative_to(tmp_path).as_posix() for s in full] == [
        "sweeps/grain", "sweeps/platform", "sweeps/slope", "runs/grid"]
    assert [s.relative_to(tmp_path).as_posix() for s in quick] == [
        "sweeps/quick/grain", "sweeps/quick/platform", "sweeps/quick/slope", "runs/quick/grid"]
    for name in ("grain", "platform", "slope"):  # the committed full layout still fits
        assert (studies.sweeps_dir(REPO / "docs/studies") / name / "table.csv").is_file()


# --------------------------------------------------------------------------- 3b. claims
def _lock(store: Path, point: dict, pid: int) -> Path:
    path = store / "points" / f"{point_key('safety_points:square', point)}.lock"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"pid": pid, "host": socket.gethostname()}))
    return path


def _in_thread(points, store: Path):
    out: list = []
    thread = threading.Thread(target=lambda: out.append(run_sweep(
        points.square, grid(a=[1, 2, 3]), store, max_workers=1, progress=False)))
    thread.start()
    deadline = time.monotonic() + 20
    while len(list((store / "points").glob("*.json"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(3 * 0.2)  # a few polls
    return thread, out


def test_a_point_claimed_by_a_live_process_is_waited_for(points, tmp_path):
    store = tmp_path / "s"
    other = subprocess.Popen(["sleep", "60"])
    try:
        lock = _lock(store, {"a": 1}, other.pid)
        thread, out = _in_thread(points, store)
        assert thread.is_alive() and sorted(points.CALLS) == [2, 3]  # 1 is the other's
        io.write_json(lock.with_suffix(".json"), {"function": "safety_points:square",
                                                  "point": {"a": 1}, "result": {"square": 99}})
        lock.unlink()
        thread.join(20)
    finally:
        other.kill()
        other.wait()
    res = out[0]
    assert (res.computed, res.reused) == (2, 1) and res.column("square") == [99, 4, 9]
    assert list((store / "points").glob("*.lock")) == []


def test_a_claim_of_a_dead_process_is_taken_over(points, tmp_path):
    store = tmp_path / "s"
    other = subprocess.Popen(["sleep", "60"])
    try:
        _lock(store, {"a": 1}, other.pid)
        thread, out = _in_thread(points, store)
        assert thread.is_alive()
    finally:
        other.kill()
        other.wait()  # dead and reaped: its lock is stale
    thread.join(20)
    assert out[0].computed == 3 and sorted(points.CALLS) == [1, 2, 3]
    assert list((store / "points").glob("*.lock")) == []


def test_claims_are_given_back_on_interrupt(points, tmp_path):
    store = tmp_path / "s"
    dead = subprocess.Popen(["true"])
    dead.wait()
    _lock(store, {"a": 1}, dead.pid).rename(
        store / "points" / f"{point_key('safety_points:interrupt_at', {'a': 1})}.lock")
    with pytest.raises(KeyboardInterrupt):
        run_sweep(points.interrupt_at, grid(a=[1, 2, 3, 4]), store, max_workers=1,
                  progress=False)
    assert len(list((store / "points").glob("*.json"))) == 2  # 1 (taken over) and 2
    assert list((store / "points").glob("*.lock")) == []


def test_a_result_stored_while_another_process_reads_is_kept(tmp_path, monkeypatch):
    """A waiting run reads a point's file while its owner renames the result in: only the
    file found unreadable may be removed, never the good one that replaced it (stop 27's CI
    saw a point computed twice and its owner's result vanish)."""
    from hopper_mj.experiments import store as store_mod

    path = store_mod.point_path(tmp_path, "k")
    path.parent.mkdir()
    assert store_mod.stored(tmp_path, "k") is None  # missing: nothing to remove
    path.write_text("{truncated")
    real_read = store_mod.read_json

    def read_then_owner_writes(p):
        try:
            return real_read(p)
        finally:  # the owner's atomic rename lands after the bad file was read
            io.write_json(path, {"result": {"square": 4}})

    monkeypatch.setattr(store_mod, "read_json", read_then_owner_writes)
    assert store_mod.stored(tmp_path, "k") is None
    monkeypatch.setattr(store_mod, "read_json", real_read)
    assert store_mod.stored(tmp_path, "k") == {"square": 4}  # the owner's result survived
    path.write_text("{truncated")
    assert store_mod.stored(tmp_path, "k") is None and not path.exists()  # bad: removed


def test_concurrent_sweeps_compute_each_point_once(points, tmp_path):
    store, log = tmp_path / "store", tmp_path / "calls.log"
    script = textwrap.dedent(
        f"""
        import sys, time; sys.path.insert(0, {str(tmp_path)!r})
        from pathlib import Path
        import safety_points
        from hopper_mj.experiments.sweep import grid, run_sweep
        Path({str(tmp_path)!r}, "ready-" + sys.argv[1]).touch()
        while not Path({str(tmp_path)!r}, "go").exists():
            time.sleep(0.01)
        r = run_sweep(safety_points.logged, grid(a=list(range(16)), log=[{str(log)!r}],
                      delay_s=[0.1]), {str(store)!r}, max_workers=1, progress=False)
        print(r.computed, r.reused)
        """
    )
    procs = [subprocess.Popen([sys.executable, "-c", script, str(i)], stdout=subprocess.PIPE,
                              text=True) for i in range(2)]
    deadline = time.monotonic() + 60
    while len(list(tmp_path.glob("ready-*"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    (tmp_path / "go").touch()
    counts = [tuple(map(int, p.communicate(timeout=120)[0].split())) for p in procs]
    calls = [int(line.split()[0]) for line in log.read_text().splitlines()]
    assert sorted(calls) == list(range(16))  # every point once, none twice
    assert sum(c for c, _ in counts) == 16 and all(c + r == 16 for c, r in counts)
    assert list((store / "points").glob("*.lock")) == []


# --------------------------------------------------------------------------- 3c. workers
def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _cmdline(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG: Linux")
def test_workers_die_with_a_killed_sweep(points, tmp_path):
    script = textwrap.dedent(
        f"""
        import sys; sys.path.insert(0, {str(tmp_path)!r})
        import safety_points
        from hopper_mj.experiments.sweep import grid, run_sweep
        run_sweep(safety_points.sleepy, grid(a=[1, 2, 3, 4]), {str(tmp_path / "s")!r},
                  max_workers=2, progress=False)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script])
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while len(workers) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
            cmdline = Path(f"/proc/{proc.pid}/cmdline").read_bytes()  # forked workers share it
            workers = [c for c in _children(proc.pid) if _cmdline(c) == cmdline]
        assert len(workers) == 2
        time.sleep(0.5)  # the workers are in sleepy()
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        deadline = time.monotonic() + 5
        while any(_running(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not any(_running(w) for w in workers)
    finally:
        for pid in [proc.pid, *workers]:
            if _running(pid):
                os.kill(pid, signal.SIGKILL)
        proc.wait()


# --------------------------------------------------------------------------- 3d. tables
def test_a_resumed_table_equals_a_fresh_one(points, tmp_path):
    pts = grid(a=[1, 2, 3, 4])
    fresh = run_sweep(points.shaped, pts, tmp_path / "fresh", max_workers=1, progress=False)
    store = tmp_path / "resumed"
    run_sweep(points.shaped, pts, store, max_workers=1, progress=False)
    for p in pts[1:]:  # keep the first point, recompute the rest
        (store / "points" / f"{point_key('safety_points:shaped', p)}.json").unlink()
    resumed = run_sweep(points.shaped, pts, store, max_workers=1, progress=False)
    assert (resumed.computed, resumed.reused) == (3, 1)
    assert (store / "table.csv").read_bytes() == (tmp_path / "fresh" / "table.csv").read_bytes()
    assert json.dumps(resumed.rows) == json.dumps(fresh.rows)


# --------------------------------------------------------------------------- 3e. failures
def test_failed_points_are_retried(points, tmp_path):
    marker = tmp_path / "marker"
    marker.touch()
    pts = [{"a": 1, "marker": str(marker)}, {"a": 2, "marker": str(tmp_path / "none")}]
    first = run_sweep(points.flaky, pts, tmp_path / "s", max_workers=1, progress=False)
    assert first.failed == 1 and "marker present" in first.rows[0]["error"]
    marker.unlink()
    again = run_sweep(points.flaky, pts, tmp_path / "s", max_workers=1, progress=False)
    assert (again.computed, again.reused, again.retried, again.failed) == (1, 1, 1, 0)
    assert again.column("value") == [1, 2] and "error" not in again.rows[0]


def test_cli_says_failed_points_were_retried(tmp_path, capsys):
    args = ["sweep", "--axis", "gamma=5,20", "--periods", "5", "--store", str(tmp_path),
            "--workers", "1"]
    assert main(args) == 0
    path = next(p for p in (tmp_path / "points").glob("*.json")
                if json.loads(p.read_text())["point"]["gamma"] == 5)
    io.write_json(path, {**json.loads(path.read_text()), "result": {"error": "RuntimeError"}})
    capsys.readouterr()
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "1 computed, 1 reused, 0 failed" in out and "1 point(s) that had failed" in out


# --------------------------------------------------------------------------- 3f. axes
def test_a_repeated_axis_is_refused(tmp_path, capsys):
    store = tmp_path / "s"
    rc = main(["sweep", "--axis", "gamma=1:2:3", "--axis", "gamma=4:5:2", "--periods", "3",
               "--store", str(store), "--workers", "1"])
    assert rc == 2
    _error_line(capsys, "--axis", "'gamma'", "one --axis")
    assert not store.exists()
