"""The local engine: the work units one after the other, each on every core of this machine."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from pinchgrasp.dataset.chunk import solve_chunk
from pinchgrasp.dataset.plan import DatasetSpec, WorkUnit
from pinchgrasp.mesh import Mesh

__all__ = ["Sink", "load_mesh", "run_local"]

#: Receives each finished unit and its rows (a pyarrow Table), in the driver.
Sink = Callable[[WorkUnit, Any], None]


def load_mesh(unit: WorkUnit) -> Mesh:
    """Load the mesh of a unit's object, named by the object (metres, object frame)."""
    return Mesh.load(unit.source.path, name=unit.source.name)


def run_local(
    spec: DatasetSpec, units: Sequence[WorkUnit], sink: Sink, *, threads: int | None = None
) -> None:
    """Compute the units in order in this process and hand each to `sink` as it finishes.

    Parameters
    ----------
    spec : DatasetSpec
        The dataset's settings.
    units : sequence of WorkUnit
        The units to compute (grouped by object: each mesh is loaded once per group).
    sink : callable
        Called as ``sink(unit, table)`` after each unit.
    threads : int, optional
        Solver threads (``solve_batch``); None uses every core.
    """
    mesh: Mesh | None = None
    for unit in units:
        if mesh is None or mesh.name != unit.source.name:
            mesh = load_mesh(unit)
        sink(unit, solve_chunk(spec, unit, mesh, threads))
