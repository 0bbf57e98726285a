"""The local engine: the work units in this process, on every core of this machine."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

from pinchgrasp.dataset.chunk import solve_chunk
from pinchgrasp.dataset.plan import DatasetSpec, WorkUnit
from pinchgrasp.mesh import Mesh

__all__ = ["Sink", "load_mesh", "run_local"]

#: Receives each finished unit and its rows (a pyarrow Table), in the driver.
Sink = Callable[[WorkUnit, Any], None]

#: Units solved at once when every core is used (two keep the cores busy through the
#: slow tail of a unit's batch).
IN_FLIGHT = 2


def load_mesh(unit: WorkUnit) -> Mesh:
    """Load the mesh of a unit's object, named by the object (metres, object frame)."""
    return Mesh.load(unit.source.path, name=unit.source.name)


def run_local(
    spec: DatasetSpec, units: Sequence[WorkUnit], sink: Sink, *, threads: int | None = None
) -> None:
    """Compute the units in this process and hand each to `sink`, in order.

    With every core (``threads`` None), :data:`IN_FLIGHT` units are solved at once from
    as many Python threads: each :func:`pinchgrasp.solve_batch` releases the GIL and they
    share one pool of solver threads, so that a unit's last slow problems do not leave
    cores idle. A unit's rows depend on the unit alone, never on what runs beside it.

    Parameters
    ----------
    spec : DatasetSpec
        The dataset's settings.
    units : sequence of WorkUnit
        The units to compute (grouped by object: each mesh is loaded once per group).
    sink : callable
        Called as ``sink(unit, table)`` after each unit, in the order of `units`.
    threads : int, optional
        Solver threads of each unit (``solve_batch``); None uses every core.
    """
    in_flight = IN_FLIGHT if threads is None else 1
    meshes: dict[str, Mesh] = {}

    def mesh_of(unit: WorkUnit) -> Mesh:
        if unit.source.name not in meshes:
            meshes.clear()  # units come grouped by object: one mesh at a time
            meshes[unit.source.name] = load_mesh(unit)
        return meshes[unit.source.name]

    with ThreadPoolExecutor(max_workers=in_flight) as pool:
        pending: deque[tuple[WorkUnit, Future[Any]]] = deque()
        for unit in units:
            pending.append((unit, pool.submit(solve_chunk, spec, unit, mesh_of(unit), threads)))
            if len(pending) >= in_flight:
                done, future = pending.popleft()
                sink(done, future.result())
        while pending:
            done, future = pending.popleft()
            sink(done, future.result())
