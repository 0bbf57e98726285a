"""The on-disk dataset: one Parquet file per work unit in an output folder, and a manifest.

Layout of ``out/`` (a folder that ``pyarrow.parquet.read_table(out)`` reads as one table)::

    _pinchgrasp_dataset.json        the settings the rows depend on (checked on resume)
    <object>-c000000.parquet        the verified grasps of chunk 0 of <object> (maybe none)
    <object>-c000001.parquet        ...

A chunk file is written under a temporary name beginning with ``.`` (which Parquet
readers skip) and renamed into place once complete, so that a file under its final name
is always whole: an interrupted run leaves complete chunks and nothing else, and the
next run skips those and computes the others. One run at a time may write to a folder.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from pinchgrasp._core import OptionError
from pinchgrasp.dataset.plan import WorkUnit

__all__ = ["MANIFEST", "ChunkStore", "read_dataset"]

#: File name of the manifest.
MANIFEST = "_pinchgrasp_dataset.json"

#: Prefix of partly written chunk files.
_TMP_PREFIX = ".tmp-"


class ChunkStore:
    """The chunk files of one dataset folder.

    Parameters
    ----------
    out : str or os.PathLike
        The dataset folder; created if missing.
    identity : dict
        :meth:`DatasetSpec.identity` of the run. A folder written with other settings is
        refused.

    Raises
    ------
    OptionError
        `out` is a file, or holds a dataset written with other settings.
    """

    def __init__(self, out: str | os.PathLike[str], identity: dict[str, Any]) -> None:
        self.out = Path(out)
        if self.out.exists() and not self.out.is_dir():
            raise OptionError(f"dataset output must be a folder, {self.out} is a file")
        self.out.mkdir(parents=True, exist_ok=True)
        manifest = self.out / MANIFEST
        if manifest.exists():
            try:
                written = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise OptionError(f"unreadable dataset manifest {manifest}: {exc}") from exc
            differ = sorted(
                k for k in set(written) | set(identity) if written.get(k) != identity.get(k)
            )
            if differ:
                details = "; ".join(
                    f"{k}: {written.get(k)!r} on disk, {identity.get(k)!r} now" for k in differ
                )
                raise OptionError(
                    f"{self.out} holds a dataset made with other settings ({details}); "
                    "resume with the same settings or write to another folder"
                )
        else:
            self._atomic_write(manifest, json.dumps(identity, indent=2).encode())
        for stale in self.out.glob(_TMP_PREFIX + "*"):  # left by a killed run
            stale.unlink(missing_ok=True)

    def path(self, unit: WorkUnit) -> Path:
        """Return the chunk file of a unit."""
        return self.out / f"{unit.source.file_key}-c{unit.chunk:06d}.parquet"

    def is_done(self, unit: WorkUnit) -> bool:
        """Return True when the unit's chunk file is on disk (complete by construction)."""
        return self.path(unit).is_file()

    def write(self, unit: WorkUnit, table: Any) -> None:
        """Write a unit's rows (a pyarrow Table) atomically; an existing file is replaced."""
        import pyarrow.parquet as pq

        target = self.path(unit)
        tmp = target.with_name(f"{_TMP_PREFIX}{os.getpid()}-{target.name}")
        meta = dict(table.schema.metadata or {})
        meta[b"pinchgrasp.unit"] = json.dumps(
            {"object": unit.source.name, "chunk": unit.chunk, "seed": unit.seed}
        ).encode()
        pq.write_table(table.replace_schema_metadata(meta), tmp)
        with open(tmp, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, target)

    def rows(self) -> int:
        """Return the number of rows in every chunk file of the folder."""
        import pyarrow.parquet as pq

        return sum(pq.read_metadata(p).num_rows for p in self.chunk_files())

    def chunk_files(self) -> list[Path]:
        """Return the complete chunk files, sorted by name."""
        return sorted(p for p in self.out.glob("*.parquet") if not p.name.startswith((".", "_")))

    @staticmethod
    def _atomic_write(path: Path, data: bytes) -> None:
        tmp = path.with_name(f"{_TMP_PREFIX}{os.getpid()}-{path.name}")
        tmp.write_bytes(data)
        os.replace(tmp, path)


def read_dataset(out: str | os.PathLike[str]) -> Any:
    """Read a dataset folder as one table, sorted by object, chunk and candidate.

    Parameters
    ----------
    out : str or os.PathLike
        The folder :func:`~pinchgrasp.dataset.build_dataset` wrote.

    Returns
    -------
    pyarrow.Table
        Every row (schema in :mod:`pinchgrasp.dataset.schema`); the order does not depend
        on the engine or on the order the chunks were written in.

    Raises
    ------
    OptionError
        `out` is not a dataset folder.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = Path(out)
    if not (folder / MANIFEST).is_file():
        raise OptionError(f"not a pinchgrasp dataset folder (no {MANIFEST}): {folder}")
    files = sorted(p for p in folder.glob("*.parquet") if not p.name.startswith((".", "_")))
    if not files:
        raise OptionError(f"dataset folder {folder} holds no chunk yet")
    tables = [pq.read_table(p) for p in files]
    table = pa.concat_tables([t.replace_schema_metadata(None) for t in tables])
    return table.sort_by(
        [("object", "ascending"), ("chunk", "ascending"), ("candidate", "ascending")]
    )
