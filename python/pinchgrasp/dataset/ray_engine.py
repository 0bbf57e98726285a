"""The Ray engine: one Ray task per work unit, spread over a cluster's workers.

The driver puts the spec (the hand travels by value, see ``Hand.__reduce__``) and each
object's mesh into the object store once, keeps a bounded window of tasks in flight, and
writes each unit's rows as soon as its task completes (``ray.wait``), in whatever order
they complete. Each task asks for
``cpus_per_task`` CPUs and runs the solver on that many threads. A task whose worker dies
is run again (``max_retries``); a task that raises (bad input) is not, and its error
stops the run after the finished units are written.
"""

from __future__ import annotations

import hashlib
from collections import Counter
from collections.abc import Sequence
from typing import Any

from pinchgrasp._extras import require
from pinchgrasp.dataset.chunk import solve_chunk
from pinchgrasp.dataset.local import Sink, load_mesh
from pinchgrasp.dataset.plan import DatasetSpec, WorkUnit
from pinchgrasp.mesh import Mesh

__all__ = ["run_ray"]


#: Meshes kept per worker process, so that the chunks of one object share one collision
#: BVH (a mesh arrives from the object store without it, and building it costs about as
#: much as solving a few problems).
_MESH_CACHE_SIZE = 4

_mesh_cache: dict[bytes, Mesh] = {}


def _cached_mesh(mesh: Mesh) -> Mesh:
    """Return an identical mesh this worker has seen before (with its BVH), else `mesh`."""
    digest = hashlib.blake2b(mesh.name.encode(), digest_size=16)
    digest.update(mesh.vertices.tobytes())
    digest.update(mesh.faces.tobytes())
    key = digest.digest()
    seen = _mesh_cache.get(key)
    if seen is not None:
        return seen
    if len(_mesh_cache) >= _MESH_CACHE_SIZE:
        _mesh_cache.pop(next(iter(_mesh_cache)))
    _mesh_cache[key] = mesh
    return mesh


def _ray_chunk(spec: DatasetSpec, unit: WorkUnit, mesh: Mesh, threads: int) -> Any:
    """Run :func:`solve_chunk` as a task."""
    return solve_chunk(spec, unit, _cached_mesh(mesh), threads)


def run_ray(
    spec: DatasetSpec,
    units: Sequence[WorkUnit],
    sink: Sink,
    *,
    address: str | None = None,
    cpus_per_task: int = 1,
    max_retries: int = 3,
    max_in_flight: int | None = None,
) -> None:
    """Compute the units as Ray tasks and hand each to `sink` as it completes.

    Parameters
    ----------
    spec : DatasetSpec
        The dataset's settings.
    units : sequence of WorkUnit
        The units to compute, submitted in this order.
    sink : callable
        Called in the driver as ``sink(unit, table)`` for each completed unit.
    address : str, optional
        The cluster to connect to (``ray.init(address=...)``) when Ray is not initialised
        yet; None starts a local cluster (or joins ``$RAY_ADDRESS``). A cluster this
        function started is shut down at its end; one already initialised is kept.
    cpus_per_task : int
        CPUs each task reserves, and the solver threads it runs.
    max_retries : int
        Times a task is run again after its worker died.
    max_in_flight : int, optional
        Tasks submitted but not yet written; None: twice the tasks the cluster runs at once.

    Raises
    ------
    MissingDependencyError
        Ray is not installed (``pip install pinchgrasp[ray]``).
    """
    ray = require("ray", "ray", "--engine ray")

    started = False
    if not ray.is_initialized():
        ray.init(address=address)
        started = True
    pending: dict[Any, WorkUnit] = {}
    try:
        task = ray.remote(_ray_chunk).options(
            num_cpus=cpus_per_task, max_retries=max_retries, retry_exceptions=False
        )
        spec_ref = ray.put(spec)
        slots = int(ray.cluster_resources().get("CPU", 1)) // cpus_per_task
        window = max_in_flight if max_in_flight is not None else max(2, 2 * slots)
        left = Counter(u.source.name for u in units)
        meshes: dict[str, Any] = {}
        queue = iter(units)

        def fill() -> None:
            while len(pending) < window:
                unit = next(queue, None)
                if unit is None:
                    return
                name = unit.source.name
                if name not in meshes:
                    meshes[name] = ray.put(load_mesh(unit))
                pending[task.remote(spec_ref, unit, meshes[name], cpus_per_task)] = unit

        fill()
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                unit = pending.pop(ref)
                sink(unit, ray.get(ref))
                left[unit.source.name] -= 1
                if left[unit.source.name] == 0:
                    meshes.pop(unit.source.name, None)  # free the object store copy
            fill()
    finally:
        for ref in pending:
            ray.cancel(ref)
        if started:
            ray.shutdown()
