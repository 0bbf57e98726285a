"""`PINCHGRASP_REQUIRE_SHARED=1` (set by .ci/run) turns missing shared assets into failures."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO, require_shared


def test_missing_assets_skip_by_default(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv("PINCHGRASP_REQUIRE_SHARED", raising=False)
    with pytest.raises(pytest.skip.Exception, match="not found"):
        require_shared(tmp_path / "no_such_folder", "shared hands")


def test_missing_assets_fail_when_required(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("PINCHGRASP_REQUIRE_SHARED", "1")
    with pytest.raises(pytest.fail.Exception, match="PINCHGRASP_REQUIRE_SHARED=1"):
        require_shared(tmp_path / "no_such_folder", "shared hands")
    assert require_shared(tmp_path, "a folder that exists") == tmp_path


def test_a_required_run_without_the_assets_stops_with_an_error(tmp_path: Path) -> None:
    # The whole switch as CI uses it: a pytest run pointed at a bogus folder fails at once.
    env = dict(os.environ, PINCHGRASP_SHARED=str(tmp_path / "bogus"), PINCHGRASP_REQUIRE_SHARED="1")
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/test_hand.py"],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode != 0, done.stdout
    assert "PINCHGRASP_REQUIRE_SHARED=1" in done.stdout + done.stderr
