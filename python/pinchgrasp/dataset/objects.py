"""Finding the object meshes of a dataset and naming them.

An object is one mesh file. Its name is the parent folder's for the YCB layout
``<id>/textured.obj`` (any file named ``textured.*`` or ``model.*`` one level down), and the
file stem otherwise. Names must be unique within a dataset: they key its rows, its chunk
files and its seeds.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from pinchgrasp._core import OptionError

__all__ = ["MESH_SUFFIXES", "ObjectSource", "find_objects", "object_name"]

#: File suffixes read as meshes (lower case).
MESH_SUFFIXES: tuple[str, ...] = (".obj", ".stl", ".ply")

#: Stems of files named after their folder (``<id>/textured.obj`` in YCB).
_FOLDER_NAMED_STEMS = ("textured", "model")

#: Characters kept in a file name made from an object name.
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]")


@dataclass(frozen=True)
class ObjectSource:
    """One object of a dataset.

    Attributes
    ----------
    name : str
        The object's name in the rows (unique in the dataset).
    path : pathlib.Path
        Its mesh file (metres, object frame ``O``).
    """

    name: str
    path: Path

    @property
    def file_key(self) -> str:
        """The name with characters other than letters, digits, ``.``, ``_``, ``-`` as ``_``."""
        return _UNSAFE.sub("_", self.name)


def object_name(path: Path) -> str:
    """Return the object name of a mesh file: its folder for ``<id>/textured.obj``, or its stem."""
    if path.stem.lower() in _FOLDER_NAMED_STEMS and path.parent.name:
        return path.parent.name
    return path.stem


def _is_mesh(path: Path) -> bool:
    return path.is_file() and path.suffix.lower() in MESH_SUFFIXES


def _scan(folder: Path) -> list[Path]:
    """Mesh files directly in `folder` and one level down (the YCB layout), sorted."""
    found = [p for p in folder.iterdir() if _is_mesh(p)]
    for sub in folder.iterdir():
        if sub.is_dir() and not sub.name.startswith("."):
            found.extend(p for p in sub.iterdir() if _is_mesh(p))
    return sorted(found)


def find_objects(
    objects: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
) -> list[ObjectSource]:
    """List the objects of a dataset, sorted by name.

    Parameters
    ----------
    objects : path or iterable of paths
        A folder (its ``.obj``, ``.stl`` and ``.ply`` files and those of its subfolders,
        one level down, as in ``ycb/<id>/textured.obj``), or mesh files and folders.

    Returns
    -------
    list of ObjectSource
        Sorted by name.

    Raises
    ------
    OptionError
        A path that does not exist or is not a mesh file, no mesh found, or two meshes
        with the same name (or the same file key).
    """
    if isinstance(objects, (str, os.PathLike)):
        items: list[Path] = [Path(objects)]
    else:
        items = [Path(p) for p in objects]
    paths: list[Path] = []
    for item in items:
        if item.is_dir():
            paths.extend(_scan(item))
        elif _is_mesh(item):
            paths.append(item)
        elif item.exists():
            raise OptionError(f"not a mesh file ({', '.join(MESH_SUFFIXES)}): {item}")
        else:
            raise OptionError(f"objects path not found: {item}")
    if not paths:
        raise OptionError(f"no mesh file ({', '.join(MESH_SUFFIXES)}) found in {items}")
    sources = sorted((ObjectSource(object_name(p), p) for p in paths), key=lambda s: s.name)
    seen: dict[str, ObjectSource] = {}
    for source in sources:
        for key in (f"name {source.name!r}", f"file key {source.file_key!r}"):
            if key in seen:
                raise OptionError(
                    f"two meshes have the same object {key}: {seen[key].path} and {source.path}"
                )
            seen[key] = source
    return sources
