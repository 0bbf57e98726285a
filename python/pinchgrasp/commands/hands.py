"""``pinchgrasp hands describe FILE``: the finger specs of a URDF or MJCF hand as a sidecar."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from pinchgrasp._core import FingerSpec, Hand

#: Decimals of the printed lengths (m) and directions: 0.1 µm.
DECIMALS = 7


def add_parser(hands: argparse.ArgumentParser) -> None:
    """Add the ``describe`` subcommand under the ``hands`` parser."""
    sub = hands.add_subparsers(dest="hands_command")
    describe = sub.add_parser(
        "describe",
        help="print a hand's finger specs (inferred when it has no sidecar) as a sidecar TOML",
    )
    describe.add_argument("file", help="a URDF (.urdf) or MJCF (.xml) hand")
    describe.add_argument(
        "--tips", nargs="+", default=None, help="tip link (URDF) or body (MJCF) names, one a finger"
    )
    describe.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the sidecar of ``args.file``; return 0."""
    path = Path(args.file)
    hand = load(path, args.tips)
    print(sidecar_text(hand, path), end="")
    return 0


def load(path: Path, tips: Sequence[str] | None) -> Hand:
    """Return the hand of a URDF or MJCF file (by the ``.xml`` suffix), specs inferred with `tips`.

    Raises
    ------
    HandFileError, UrdfError, FingerSpecError, pinchgrasp.mjcf.MjcfError, ...
        From loading the file.
    """
    if path.suffix.lower() == ".xml":
        return Hand.from_mjcf(path, tips=tips)
    return Hand.from_urdf(path, tips=tips)


def _number(v: float) -> str:
    r = round(float(v), DECIMALS)
    return repr(r + 0.0)  # + 0.0: no "-0.0"


def _vector(v: Sequence[float]) -> str:
    return "[" + ", ".join(_number(x) for x in v) + "]"


def finger_table(spec: FingerSpec) -> str:
    """Return one ``[[finger]]`` table of a sidecar (m, distal link frame)."""
    start, end = spec.segment
    return (
        "[[finger]]\n"
        f'name = "{spec.name}"\n'
        f'link = "{spec.link}"\n'
        f"segment_start = {_vector(start)}\n"
        f"segment_end = {_vector(end)}\n"
        f"pad = {_vector(spec.pad)}\n"
        f"radius = {_number(spec.radius)}\n"
    )


def sidecar_text(hand: Hand, source: Path) -> str:
    """Return `hand`'s finger specs as sidecar TOML, with a header saying where they came from."""
    urdf = hand.urdf_path
    how = (
        f"# URDF written from the MJCF: {urdf}\n# Load with Hand.from_mjcf({source.name!r}, "
        "fingers=Hand.from_sidecar(THIS_FILE, urdf=THAT_URDF).finger_specs).\n"
        if source.suffix.lower() == ".xml"
        else f"# Save as {source.stem}.hand.toml beside {source.name}; Hand.from_urdf reads it.\n"
    )
    header = (
        f"# pinchgrasp hand sidecar for {source.name} ({hand.name}): finger specs as loaded,\n"
        "# inferred from the tree and collision geometry unless a sidecar was found.\n"
        "# Units: metres, vectors in the `link` frame; pad: the palmar side.\n"
        f"{how}"
    )
    return header + "".join("\n" + finger_table(s) for s in hand.finger_specs)
