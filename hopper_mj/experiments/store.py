"""The store of a sweep: its definition, its points' results and the claims on them.

A store is a folder: ``sweep.json`` (the function, a hash of the point keys and the model's
fingerprint), ``points/<key>.json`` (one finished point, written atomically) and
``points/<key>.lock`` (pid and host of the process computing it). :mod:`hopper_mj.experiments.sweep`
schedules the work; this module owns the files.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import time
from pathlib import Path
from typing import Any

import reduced
from hopper_mj.errors import SweepStoreConflict
from hopper_mj.io import create_json, read_json, write_json

SCHEMA_VERSION = 3  # 2: sweep.json records the definition (points_sha256); 3: model_sha256
MODEL_PACKAGES = ("hopper_core", "reduced", "hopper_mj/physics", "hopper_mj/engine")
"""The code a stored result depends on: any change to it makes old stores another sweep."""


def model_fingerprint() -> str:
    """sha256 (20 hex digits) of every .py and .c file of :data:`MODEL_PACKAGES`, so a store
    of results from another version of the model is refused, not silently reused."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        root = Path(reduced.__file__).resolve().parent.parent
        h = hashlib.sha256()
        for pkg in MODEL_PACKAGES:
            for f in sorted((root / pkg).glob("*")):
                if f.suffix in (".py", ".c"):
                    h.update(f"{pkg}/{f.name}\n".encode())
                    h.update(f.read_bytes())
        _FINGERPRINT = h.hexdigest()[:20]
    return _FINGERPRINT


_FINGERPRINT: str | None = None

EMPTY_LOCK_STALE_S = 30.0  # a lock still empty this long lost its writer between open and write


def record_definition(store: Path, fn_name: str, keys: list[str]) -> None:
    """Write sweep.json (function, number and hash of the sorted point keys, the model's
    fingerprint); refuse a store that records another sweep or another model."""
    digest = hashlib.sha256("\n".join(sorted(keys)).encode()).hexdigest()[:20]
    mine = {"schema": SCHEMA_VERSION, "function": fn_name, "n_points": len(keys),
            "points_sha256": digest, "model_sha256": model_fingerprint()}
    path = store / "sweep.json"
    if create_json(path, mine):  # a new store (of two racing sweeps, one creates it)
        return
    old = read_json(path)
    if (old.get("points_sha256"), old.get("function")) != (digest, fn_name):
        raise SweepStoreConflict(
            f"sweep store {str(store)!r} holds another sweep ({old.get('function')}, "
            f"{old.get('n_points')} points) than this one ({fn_name}, {len(keys)} points, "
            "a different set); use another store or delete it")
    if old.get("model_sha256") != mine["model_sha256"]:
        raise SweepStoreConflict(
            f"sweep store {str(store)!r} holds results of another version of the model "
            f"(model {old.get('model_sha256', 'unrecorded')}, this one "
            f"{mine['model_sha256']}): its numbers would be stale; delete it (or use "
            "another store) to recompute")


def point_path(store: Path, key: str, suffix: str = ".json") -> Path:
    return store / "points" / f"{key}{suffix}"


def stored(store: Path, key: str) -> dict[str, Any] | None:
    """The stored result of a point, or None (an unreadable file is removed: recompute)."""
    path = point_path(store, key)
    try:
        inode = path.stat().st_ino
    except FileNotFoundError:
        return None
    try:
        return read_json(path)["result"]
    except (ValueError, KeyError, TypeError):
        try:  # remove only the file found unreadable, not one another process renamed in since
            if path.stat().st_ino == inode:
                path.unlink()
        except FileNotFoundError:
            pass
        return None


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, someone else's
        return True
    try:  # a killed process its parent has not reaped yet is a zombie: dead
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:  # gone meanwhile (Linux), or no /proc to ask (then assume alive)
        return not Path("/proc").is_dir()
    return stat.rpartition(")")[2].split()[0] != "Z"


def _lock_is_stale(text: str, mtime: float) -> bool:
    """A lock is stale when its process, on this host, is dead (other hosts: never)."""
    try:
        owner = json.loads(text)
        pid, host = int(owner["pid"]), str(owner["host"])
    except (ValueError, KeyError, TypeError):
        return time.time() - mtime > EMPTY_LOCK_STALE_S
    return host == socket.gethostname() and not _pid_alive(pid)


def _read_lock(path: Path) -> tuple[str, float] | None:
    try:
        return path.read_text(), path.stat().st_mtime
    except FileNotFoundError:
        return None


def _create_lock(path: Path) -> bool:
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    with os.fdopen(fd, "w") as f:
        json.dump({"pid": os.getpid(), "host": socket.gethostname()}, f)
    return True


def _claim(path: Path) -> bool:
    """Create a point's lock (O_EXCL: one process wins); take over a stale one."""
    if _create_lock(path):
        return True
    seen = _read_lock(path)
    if seen is not None and not _lock_is_stale(*seen):
        return False
    if seen is not None and _read_lock(path) == seen:  # remove only the lock judged stale
        path.unlink(missing_ok=True)
    return _create_lock(path)


def lock_is_free(path: Path) -> bool:
    seen = _read_lock(path)
    return seen is None or _lock_is_stale(*seen)


class Run:
    """One run_sweep call's state: the results so far and the claims this process holds."""

    def __init__(self, store: Path, fn_name: str, seen: dict[str, dict[str, Any] | None]):
        self.store, self.fn_name, self.seen = store, fn_name, seen
        self.results = {k: r for k, r in seen.items() if r is not None and "error" not in r}
        self.held: set[str] = set()
        self.computed = self.retried = 0
        self.bar: Any = None

    def take(self, key: str) -> str:
        """Claim a point: "mine" (to compute), "theirs" (a live process has it) or "done"
        (another process stored it meanwhile)."""
        if not _claim(point_path(self.store, key, ".lock")):
            return "theirs"
        self.held.add(key)
        if self.adopt(key):
            self.release(key)
            return "done"
        return "mine"

    def adopt(self, key: str) -> bool:
        """Take the result another process stored after this run looked, if there is one."""
        result = stored(self.store, key)
        if result is None or result == self.seen[key]:
            return False
        self._done(key, result)
        return True

    def store_unit(self, unit: list[tuple[str, dict[str, Any]]],
                   results: list[dict[str, Any]]) -> None:
        for (key, point), result in zip(unit, results, strict=True):
            path = write_json(point_path(self.store, key),
                              {"function": self.fn_name, "point": point, "result": result})
            self.computed += 1
            self.retried += int(self.seen[key] is not None)
            self._done(key, read_json(path)["result"])  # the stored JSON, as when reused
            self.release(key)

    def _done(self, key: str, result: dict[str, Any]) -> None:
        self.results[key] = result
        if self.bar is not None:
            self.bar.update(1)

    def release(self, key: str) -> None:
        point_path(self.store, key, ".lock").unlink(missing_ok=True)
        self.held.discard(key)

    def close(self) -> None:
        for key in list(self.held):  # failure or interrupt: give the claims back
            self.release(key)
        if self.bar is not None:
            self.bar.close()


