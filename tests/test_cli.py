"""The command line: `pinchgrasp demo` and `pinchgrasp hands`."""

from __future__ import annotations

import doctest
import subprocess
import sys

import pytest

import pinchgrasp as pg
from pinchgrasp.cli import main


def test_demo_prints_a_feasible_pinch(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert "feasible: True" in out
    assert "thumb" in out and "index" in out and " mm" in out
    assert "wrist X_WH" in out
    hand = pg.Hand.dlr_hand2()
    for name in hand.joint_names:
        assert name in out
    assert "deg" in out


def test_hands_lists_builtins(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["hands"]) == 0
    out = capsys.readouterr().out
    assert "dlr2" in out and "12 DOF" in out


def test_python_dash_m() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "pinchgrasp", "hands"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    assert "dlr2" in done.stdout


def test_no_command_is_an_error() -> None:
    with pytest.raises(SystemExit) as info:
        main([])
    assert info.value.code == 2


def test_package_docstring_example() -> None:
    result = doctest.testmod(pg, verbose=False)
    assert result.attempted >= 4
    assert result.failed == 0
