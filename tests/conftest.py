"""Shared fixtures."""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import pytest


@pytest.fixture()
def point_module(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                 ) -> Callable[[str, str], ModuleType]:
    """A loader of sweep point functions: ``load(name, source)`` writes ``source`` as module
    ``name`` in tmp_path, puts it on sys.path (worker processes find it too) and imports it
    afresh."""
    def load(name: str, source: str) -> ModuleType:
        (tmp_path / f"{name}.py").write_text(source)
        monkeypatch.syspath_prepend(str(tmp_path))
        return importlib.reload(importlib.import_module(name))

    return load


BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="session")
def load_benchmark() -> Callable[[str], ModuleType]:
    """``load(name)``: the script benchmarks/<name>.py as a module, with benchmarks/ on
    sys.path while it imports (the scripts import their neighbours, as when run there)."""
    def load(name: str) -> ModuleType:
        sys.path.insert(0, str(BENCHMARKS))
        try:
            spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
            assert spec is not None and spec.loader is not None
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
        finally:
            sys.path.remove(str(BENCHMARKS))
        return module

    return load
