"""The benchmark scripts import against this package.

A name the package drops, but a script still imports, fails here rather than at the next
benchmark run. Scripts whose optional peers (Drake, Ray, pyarrow, ...) are not installed
are skipped with the missing module's name.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
#: Top-level modules a benchmark may need that the test extras do not install.
OPTIONAL = {"matplotlib", "pyarrow", "pydrake", "ray", "scipy", "tqdm", "trimesh"}


@pytest.mark.parametrize("script", sorted(p.stem for p in BENCHMARKS.glob("*.py")))
def test_the_benchmark_script_imports(script: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    try:
        module = importlib.import_module(script)
    except ModuleNotFoundError as exc:
        if exc.name is not None and exc.name.split(".")[0] in OPTIONAL:
            pytest.skip(f"benchmarks/{script}.py needs {exc.name}")
        raise
    assert module.__file__ is not None and Path(module.__file__).parent == BENCHMARKS
