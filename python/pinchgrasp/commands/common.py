"""What the subcommands share: naming a hand or an object, progress bars, fingers."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable
from pathlib import Path

from pinchgrasp._core import HandFileError, OptionError
from pinchgrasp.hands import load_hand, parse_names
from pinchgrasp.mesh import Mesh
from pinchgrasp.progress import ProgressBar

__all__ = [
    "ProgressBar",
    "add_collision_arguments",
    "add_collision_mode_arguments",
    "add_hand_arguments",
    "add_progress_argument",
    "avoid_collisions",
    "load_hand",
    "load_object",
    "parse_fingers",
    "parse_grasp",
    "progress_enabled",
]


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
    names = list(parse_names(text))
    if not names:
        raise OptionError(f"--fingers {text!r}: give finger names separated by commas")
    return names


def parse_grasp(text: str) -> str | list[str]:
    """``pinch``, ``precision``, or one per finger separated by commas."""
    parts = [g.strip() for g in text.split(",") if g.strip()]
    return parts[0] if len(parts) == 1 else parts


def progress_enabled(args: argparse.Namespace) -> bool:
    """Bars unless ``--no-progress`` or ``PINCHGRASP_NO_PROGRESS`` is set."""
    return not getattr(args, "no_progress", False) and not os.environ.get("PINCHGRASP_NO_PROGRESS")


def add_collision_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--avoid-collisions`` / ``--check-only`` and ``--collision-depth``.

    Neither of the first two given means avoid (:func:`avoid_collisions` reads them);
    ``--collision-depth`` is None when not given.
    """
    add_collision_mode_arguments(parser)
    parser.add_argument(
        "--collision-depth",
        choices=("first", "deepest"),
        default=None,
        help="depth reported per colliding link: the first penetration found (a lower bound, "
        "default) or the deepest (dearer)",
    )


def add_collision_mode_arguments(parser: argparse.ArgumentParser) -> argparse._ActionsContainer:
    """Add the exclusive ``--avoid-collisions`` / ``--check-only`` and return their group.

    A caller may add further exclusive modes to the group (``dataset --no-collisions``).
    """
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument(
        "--avoid-collisions",
        action="store_true",
        help="push the hand out of the object while solving (the default with an object)",
    )
    mode.add_argument(
        "--check-only",
        action="store_true",
        help="only check the answers for collisions, do not avoid them (faster; most pinches "
        "then collide)",
    )
    return mode


def avoid_collisions(args: argparse.Namespace) -> bool:
    """Whether the parsed arguments ask to avoid collisions: yes unless ``--check-only``."""
    return not args.check_only


def add_progress_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--no-progress``."""
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


Runner = Callable[[argparse.Namespace], int]
