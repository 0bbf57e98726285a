"""The main job on a plain install: no optional package is needed to plan or build a dataset.

Each test runs a fresh interpreter in which the optional packages (the extras' and the
tests' own) cannot be imported, as after ``pip install .`` without an extra; an option
that needs one fails with one line naming the extra and exit status 2.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from dataset_helpers import make_objects

#: What a plain install lacks: every extra's packages and the tests' cross-checks.
OPTIONAL = ("scipy", "trimesh", "matplotlib", "mpl_toolkits", "plotly", "ray", "rtree")

_BLOCKER = f"""
import importlib.abc, sys

class _Absent(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {OPTIONAL!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
        return None

sys.meta_path.insert(0, _Absent())
from pinchgrasp.cli import main
raise SystemExit(main(sys.argv[1:]))
"""


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    """Run ``pinchgrasp ARGS`` in a fresh interpreter without the optional packages."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_BLOCKER), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
        env={**os.environ, "PINCHGRASP_NO_PROGRESS": "1"},
    )


def test_plan_writes_its_result_without_any_extra(tmp_path: Path) -> None:
    done = _cli(["plan", "pen", "--candidates", "4", "--out", "r.json"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "r.json").stat().st_size > 0


def test_dataset_writes_rows_without_any_extra(tmp_path: Path) -> None:
    objects = make_objects(tmp_path / "objects")
    args = ["dataset", "--objects", str(objects), "--per-object", "2", "--out", "d.parquet"]
    done = _cli(args, tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "d.parquet").is_dir()


@pytest.mark.parametrize(
    ("args", "extra"),
    [
        (["plan", "pen", "--candidates", "2", "--render", "p.png"], "render"),
        (["plan", "pen", "--candidates", "2", "--html", "p.html"], "render"),
        (["dataset", "--objects", "objects", "--per-object", "1", "--engine", "ray"], "ray"),
    ],
)
def test_an_option_that_needs_an_extra_names_it_in_one_line(
    tmp_path: Path, args: list[str], extra: str
) -> None:
    make_objects(tmp_path / "objects")
    done = _cli(args, tmp_path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and f"pinchgrasp[{extra}]" in lines[0], done.stderr
