"""Naming a hand: a :class:`Hand`, a built-in name, a URDF file or a sidecar file.

One loader for the command line and the Python API (:func:`pinchgrasp.dataset.build_dataset`),
so that a name means the same hand everywhere. A built-in name (``"dlr2"``) wins over a
file of that name in the working directory; files are told apart by their suffix.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from pinchgrasp._core import Hand, HandFileError, UnknownNameError

__all__ = ["load_hand", "parse_names"]


def load_hand(hand: Hand | str | os.PathLike[str], sidecar: str | None = None) -> Hand:
    """Return the hand given as a Hand, a built-in name, a URDF file or a sidecar.

    Parameters
    ----------
    hand : Hand, str or os.PathLike
        A :class:`Hand` (returned as it is); a name of :meth:`Hand.builtin_names`
        (``"dlr2"``); a ``.urdf`` file (with its ``.hand.toml`` sidecar beside it, or
        `sidecar`, or finger specs inferred from the model); an MJCF ``.xml`` file
        (:meth:`Hand.from_mjcf`, the ``mjcf`` extra); or a ``.toml`` sidecar (which names
        its URDF).
    sidecar : str, optional
        The finger specs (TOML) of a URDF given as `hand`.

    Returns
    -------
    Hand

    Raises
    ------
    UnknownNameError
        A string that is neither a built-in name nor an existing file.
    HandFileError
        A file that is neither ``.urdf`` nor ``.toml``, or a `sidecar` given with a
        Hand, a built-in name or a sidecar.
    UrdfError, SidecarError, ...
        As :meth:`Hand.from_urdf` and :meth:`Hand.from_sidecar`.
    """
    if isinstance(hand, Hand):
        _no_sidecar(sidecar, "a Hand")
        return hand
    text = os.fspath(hand)
    if text in Hand.builtin_names():
        _no_sidecar(sidecar, f"the built-in hand {text!r}")
        return Hand.builtin(text)
    path = Path(text)
    if not path.is_file():
        raise UnknownNameError(
            f"unknown hand {text!r}: not a built-in ({', '.join(Hand.builtin_names())}) "
            "and no such file"
        )
    suffix = path.suffix.lower()
    if suffix == ".toml":
        _no_sidecar(sidecar, "a sidecar file")
        return Hand.from_sidecar(path)
    if suffix == ".urdf":
        return Hand.from_urdf(path, sidecar=sidecar)
    if suffix == ".xml":
        _no_sidecar(sidecar, "an MJCF file")
        return Hand.from_mjcf(path)
    raise HandFileError(f"a hand file must be a .urdf, an MJCF .xml or a .toml sidecar, got {path}")


def _no_sidecar(sidecar: str | None, what: str) -> None:
    """Refuse a sidecar that would be ignored."""
    if sidecar is not None:
        raise HandFileError(f"--sidecar {sidecar!r} applies to a URDF file, not to {what}")


def parse_names(names: str | Sequence[str]) -> tuple[str, ...]:
    """Return names given as a sequence or as one comma-separated string (``"thumb,index"``)."""
    if isinstance(names, str):
        return tuple(n.strip() for n in names.split(",") if n.strip())
    return tuple(names)
