"""What the subcommands share: naming a hand or an object, progress bars, fingers."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pinchgrasp._core import Hand, HandFileError, OptionError, UnknownNameError
from pinchgrasp.mesh import Mesh


def add_hand_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--hand`` and ``--sidecar``."""
    parser.add_argument(
        "--hand",
        default="dlr2",
        help="a built-in hand (see `pinchgrasp hands`), a URDF file, an MJCF .xml file, or "
        "a .hand.toml sidecar (default dlr2)",
    )
    parser.add_argument(
        "--sidecar", default=None, help="finger specs (TOML) for a URDF given to --hand"
    )


def load_hand(spec: str, sidecar: str | None = None) -> Hand:
    """Return the hand named by ``--hand`` (built-in name, URDF or sidecar path).

    Raises
    ------
    UnknownNameError
        Neither a built-in name nor an existing file.
    HandFileError, UrdfError, SidecarError, ...
        From loading the files.
    """
    path = Path(spec)
    if sidecar is not None and not path.is_file():
        raise HandFileError(f"--hand {spec!r}: URDF file not found (with --sidecar {sidecar})")
    if path.is_file():
        if path.name.endswith(".toml"):
            return Hand.from_sidecar(path)
        if path.suffix.lower() == ".xml":
            return Hand.from_mjcf(path)
        return Hand.from_urdf(path, sidecar=sidecar)
    if spec in Hand.builtin_names():
        return Hand.builtin(spec)
    raise UnknownNameError(
        f"--hand {spec!r}: not a built-in hand ({', '.join(Hand.builtin_names())}) and no such file"
    )


def load_object(spec: str, scale: float = 1.0) -> Mesh:
    """Return the object named on the command line: a mesh file or an example name.

    Raises
    ------
    HandFileError
        Neither an existing file nor an example name, or an unreadable file.
    """
    from pinchgrasp.examples import EXAMPLES, example_mesh

    path = Path(spec)
    if not path.exists() and spec in EXAMPLES:
        return example_mesh(spec)
    if not path.exists():
        raise HandFileError(
            f"object {spec!r}: no such mesh file, and not an example ({', '.join(EXAMPLES)})"
        )
    return Mesh.load(path, scale=scale)


def parse_fingers(text: str) -> list[str]:
    """Split ``thumb,index`` into finger names."""
    names = [f.strip() for f in text.split(",") if f.strip()]
    if not names:
        raise OptionError(f"--fingers {text!r}: give finger names separated by commas")
    return names


def parse_grasp(text: str) -> str | list[str]:
    """``pinch``, ``precision``, or one per finger separated by commas."""
    parts = [g.strip() for g in text.split(",") if g.strip()]
    return parts[0] if len(parts) == 1 else parts


class ProgressBar:
    """A tqdm bar on stderr driven by ``(done, total)`` callbacks; silent when disabled."""

    def __init__(self, description: str, enabled: bool = True) -> None:
        self._description = description
        self._enabled = enabled
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        """Advance the bar to `done` of `total`."""
        if not self._enabled:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total, desc=self._description, file=sys.stderr, unit="problem", leave=False
            )
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        """Remove the bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def progress_enabled(args: argparse.Namespace) -> bool:
    """Bars unless ``--no-progress`` or ``PINCHGRASP_NO_PROGRESS`` is set."""
    return not getattr(args, "no_progress", False) and not os.environ.get("PINCHGRASP_NO_PROGRESS")


def add_collision_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--avoid-collisions`` and ``--collision-depth`` (None when not given)."""
    parser.add_argument(
        "--avoid-collisions",
        action="store_true",
        help="push the hand out of the object while solving (slower; default: check only)",
    )
    parser.add_argument(
        "--collision-depth",
        choices=("first", "deepest"),
        default=None,
        help="depth reported per colliding link: the first penetration found (a lower bound, "
        "default) or the deepest (dearer)",
    )


def add_progress_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--no-progress``."""
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


Runner = Callable[[argparse.Namespace], int]
