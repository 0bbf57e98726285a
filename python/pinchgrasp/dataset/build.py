"""`build_dataset`: verified grasps over a folder of meshes, written to Parquet in chunks."""

from __future__ import annotations

import os
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pinchgrasp._core import (
    Hand,
    OptionError,
    RepeatedFingerError,
    SolveOptions,
    UnknownNameError,
)
from pinchgrasp._extras import require
from pinchgrasp.dataset.chunk import chunk_counts
from pinchgrasp.dataset.local import run_local
from pinchgrasp.dataset.objects import find_objects
from pinchgrasp.dataset.plan import (
    DEFAULT_CHUNK_SIZE,
    ENGINES,
    GRASP_TYPES,
    DatasetSpec,
    WorkUnit,
    plan_units,
)
from pinchgrasp.dataset.ray_engine import run_ray
from pinchgrasp.dataset.store import ChunkStore
from pinchgrasp.hands import load_hand, parse_names
from pinchgrasp.planning.pipeline import StageCounts, pipeline_options
from pinchgrasp.progress import ProgressBar

__all__ = ["DatasetReport", "build_dataset"]


@dataclass(frozen=True)
class DatasetReport:
    """What a :func:`build_dataset` run did.

    Attributes
    ----------
    out : pathlib.Path
        The dataset folder.
    engine : str
        ``"local"`` or ``"ray"``.
    objects : int
        Objects in the dataset.
    chunks : int
        Work units in the dataset.
    chunks_skipped : int
        Units already on disk when the run started (resumed).
    chunks_written : int
        Units this run computed and wrote.
    candidates : int
        Contact sets this run solved.
    force_closure : int
        Of those, the force-closure ones.
    feasible : int
        Of those, the ones the solver verified (before the collision check).
    colliding : int
        Of those, the ones the collision check found colliding (not written unless
        ``keep_colliding``).
    grasps : int
        Verified grasps (rows) this run wrote.
    rows : int
        Rows in the folder at the end, earlier runs' included.
    seconds : float
        Wall-clock time of the run from its first unit to its last write (including Ray's
        start-up when the run starts a cluster), seconds.
    collisions_checked : bool
        Whether grasps were checked for collisions (hand against object and itself).
    """

    out: Path
    engine: str
    objects: int
    chunks: int
    chunks_skipped: int
    chunks_written: int
    candidates: int
    force_closure: int
    feasible: int
    colliding: int
    grasps: int
    rows: int
    seconds: float
    collisions_checked: bool

    @property
    def complete(self) -> bool:
        """True when every unit of the dataset is on disk."""
        return self.chunks_skipped + self.chunks_written == self.chunks

    @property
    def stages(self) -> StageCounts:
        """Counts of each stage in this run (candidates, force closure, verified, free).

        Without the collision check, every verified grasp counts as collision free.
        """
        return StageCounts(
            self.candidates, self.force_closure, self.feasible, self.feasible - self.colliding
        )

    @property
    def grasps_per_second(self) -> float:
        """Verified grasps written per second of this run."""
        return self.grasps / self.seconds if self.seconds > 0 else 0.0


def build_dataset(
    objects: str | os.PathLike[str] | Iterable[str | os.PathLike[str]],
    hand: Hand | str | os.PathLike[str],
    fingers: str | Sequence[str],
    grasp: str | Sequence[str] = "pinch",
    *,
    per_object: int = 256,
    out: str | os.PathLike[str] = "grasps.parquet",
    engine: str = "local",
    address: str | None = None,
    seed: int = 0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    options: SolveOptions | None = None,
    friction: float = 0.5,
    samples: int = 2000,
    check_collisions: bool = True,
    avoid_collisions: bool | None = None,
    keep_colliding: bool = False,
    simulate: bool = False,
    threads: int | None = None,
    cpus_per_task: int = 1,
    max_retries: int = 3,
    max_chunks: int | None = None,
    progress: bool = True,
) -> DatasetReport:
    """Build (or resume) a dataset of verified grasps over a set of object meshes.

    For every object, ``per_object`` candidate contact sets are sampled on its surface
    and solved in chunks of ``chunk_size`` by the pipeline that :func:`pinchgrasp.planning.plan`
    runs too (:mod:`pinchgrasp.planning.pipeline`: for three or more fingers each set
    in both orders of its side-by-side contacts), the object an obstacle whose
    collisions the solver avoids, and every verified collision-free grasp becomes one
    row (columns in :mod:`pinchgrasp.dataset.schema`; frames: the object frame ``O`` is
    the world frame, the wrist pose is ``X_OH``; metres and radians). Each (object, chunk)
    is one work unit with its own seed and its own Parquet file in `out`, written whole
    or not at all: a run that was interrupted is resumed by calling again with the same
    arguments, which computes only the missing units. The rows do not depend on the
    engine, the number of workers or threads, or interruptions.

    Parameters
    ----------
    objects : path or iterable of paths
        A folder of meshes (``.obj``, ``.stl``, ``.ply``; the YCB layout
        ``<id>/textured.obj`` is named by ``<id>``), or mesh files. Metres.
    hand : Hand, str or os.PathLike
        A Hand, a built-in name (``"dlr2"``), a URDF (with its sidecar) or a sidecar.
    fingers : str or sequence of str
        One finger per contact (``"thumb,index"`` or ``["thumb", "index"]``); contact 0
        is the opposing one.
    grasp : str or sequence of str
        ``"pinch"`` or ``"precision"``, for all contacts or one per contact.
    per_object : int
        Candidate contact sets tried per object (the verified ones are kept).
    out : str or os.PathLike
        The dataset folder (``pyarrow.parquet.read_table(out)`` reads it;
        :func:`~pinchgrasp.dataset.read_dataset` reads it in row order).
    engine : {"local", "ray"}
        ``"local"``: the units one after the other in this process, each on every core.
        ``"ray"``: one Ray task per unit (``pip install pinchgrasp[ray]``).
    address : str, optional
        Ray cluster address, when Ray is not initialised yet; None starts a local
        cluster. Ignored by the local engine.
    seed : int
        Dataset seed, in [0, 2**62).
    chunk_size : int
        Candidate contact sets per work unit.
    options : SolveOptions, optional
        Solver settings; None: ``SolveOptions(max_restarts=16)``, as for
        :func:`pinchgrasp.planning.plan`.
    friction : float
        Coulomb friction coefficient of the contact sampling and its quality.
    samples : int
        Surface points sampled per chunk.
    check_collisions : bool
        Check every grasp for collisions of the hand with the object and with itself,
        and keep only collision-free ones (unless `keep_colliding`). False: no check,
        no avoidance, every verified grasp is a row (``collision_free`` None).
    avoid_collisions : bool, optional
        Let the solver push the hand out of the object (``avoid_collisions`` of
        :func:`pinchgrasp.solve_batch`); None (the default): whenever collisions are
        checked. False: only check the answers (faster, but most pinches then collide).
    keep_colliding : bool
        Also write colliding grasps as rows (``collision_free`` False).
    simulate : bool
        Test each row's grasp in MuJoCo (:mod:`pinchgrasp.sim`, the ``sim`` extra) and add
        the columns ``held``, ``displacement`` (m), ``rotation`` (rad) and
        ``failed_direction``; in the Ray workers too.
    threads : int, optional
        Solver threads of the local engine; None uses every core.
    cpus_per_task : int
        Ray: CPUs each task reserves and solver threads it runs.
    max_retries : int
        Ray: reruns of a task whose worker died.
    max_chunks : int, optional
        Compute at most this many units in this run, then return (a time-sliced run; the
        next call goes on).
    progress : bool
        Show a progress bar with the grasps per second on stderr (needs tqdm).

    Returns
    -------
    DatasetReport

    Raises
    ------
    OptionError
        A bad number or engine, no meshes found, `out` holding a dataset made with other
        settings, or collision checks asked for from a build without them.
    UnknownNameError, HandFileError, ShapeError, ...
        A bad hand, finger or grasp name, or an unreadable mesh.
    """
    if engine not in ENGINES:
        raise OptionError(f"engine must be one of {ENGINES}, got {engine!r}")
    if cpus_per_task < 1 or max_retries < 0 or (max_chunks is not None and max_chunks < 0):
        raise OptionError(
            "cpus_per_task must be >= 1, max_retries and max_chunks >= 0, got "
            f"{cpus_per_task}, {max_retries}, {max_chunks}"
        )
    if simulate:
        require("mujoco", "sim", "simulate")
    the_hand = load_hand(hand)
    finger_names = parse_names(fingers)
    kinds = (grasp,) * len(finger_names) if isinstance(grasp, str) else tuple(grasp)
    _check_names(the_hand, finger_names, kinds)
    spec = DatasetSpec(
        hand=the_hand,
        fingers=finger_names,
        grasp=kinds,
        per_object=per_object,
        chunk_size=chunk_size,
        seed=seed,
        options=pipeline_options(options),
        friction=friction,
        samples=samples,
        check_collisions=check_collisions,
        avoid_collisions=check_collisions if avoid_collisions is None else avoid_collisions,
        keep_colliding=keep_colliding,
        simulate=simulate,
    )
    sources = find_objects(objects)
    units = plan_units(spec, sources)
    store = ChunkStore(out, spec.identity())
    todo = [u for u in units if not store.is_done(u)]
    skipped = len(units) - len(todo)
    if max_chunks is not None:
        todo = todo[:max_chunks]
    total = sum(u.count for u in todo)
    bar = ProgressBar("dataset", progress, unit="cand", total=total, leave=True)
    tally = dict.fromkeys(
        ("chunks", "candidates", "force_closure", "feasible", "colliding", "grasps"), 0
    )

    def sink(unit: WorkUnit, table: Any) -> None:
        store.write(unit, table)
        counts = chunk_counts(table)
        tally["chunks"] += 1
        tally["candidates"] += counts["candidates"]
        tally["force_closure"] += counts.get("force_closure", 0)
        tally["feasible"] += counts["feasible"]
        tally["colliding"] += counts["colliding"]
        tally["grasps"] += table.num_rows
        bar.advance(unit.count, grasps=tally["grasps"])

    start = time.perf_counter()
    try:
        if engine == "local":
            run_local(spec, todo, sink, threads=threads)
        else:
            run_ray(
                spec,
                todo,
                sink,
                address=address,
                cpus_per_task=cpus_per_task,
                max_retries=max_retries,
            )
    finally:
        bar.close()
    seconds = time.perf_counter() - start
    return DatasetReport(
        out=store.out,
        engine=engine,
        objects=len(sources),
        chunks=len(units),
        chunks_skipped=skipped,
        chunks_written=tally["chunks"],
        candidates=tally["candidates"],
        force_closure=tally["force_closure"],
        feasible=tally["feasible"],
        colliding=tally["colliding"],
        grasps=tally["grasps"],
        rows=store.rows(),
        seconds=seconds,
        collisions_checked=spec.check_collisions,
    )


def _check_names(hand: Hand, fingers: Sequence[str], grasp: Sequence[str]) -> None:
    """Refuse unknown or repeated fingers and unknown grasp types before any work starts."""
    unknown = [f for f in fingers if f not in hand.finger_names]
    if unknown:
        raise UnknownNameError(
            f"unknown finger(s) {', '.join(unknown)} of hand {hand.name!r} "
            f"(fingers: {', '.join(hand.finger_names)})"
        )
    repeated = sorted({f for f in fingers if list(fingers).count(f) > 1})
    if repeated:
        raise RepeatedFingerError(f"finger(s) {', '.join(repeated)} named for several contacts")
    bad = [g for g in grasp if g not in GRASP_TYPES]
    if bad:
        raise UnknownNameError(f"unknown grasp type(s) {bad}; known: {', '.join(GRASP_TYPES)}")
