"""What a dataset is made of: its settings, its work units and their seeds.

A dataset is cut into work units, one per (object, chunk index): chunk ``c`` of an object
holds candidates ``c * chunk_size`` up to ``per_object`` of it. Each unit's seed is derived
from the dataset seed, the object's name and the chunk index alone (not from the order or
number of objects, nor from which engine or worker runs it), so a unit gives the same rows
wherever and whenever it is computed.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from pinchgrasp._core import Hand, OptionError, SolveOptions, __version__
from pinchgrasp.dataset.objects import ObjectSource

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "ENGINES",
    "GRASP_TYPES",
    "DatasetSpec",
    "WorkUnit",
    "chunk_seed",
    "plan_units",
]

#: Seeds are kept below this so that ``seed + candidate`` stays a valid int64 and u64.
_SEED_BITS = 62

#: Version of the chunk-file layout and row schema.
FORMAT_VERSION = 2

#: Candidate contact sets per work unit by default (a few hundred milliseconds of work).
DEFAULT_CHUNK_SIZE = 64

#: The engines of :func:`~pinchgrasp.dataset.build_dataset`.
ENGINES = ("local", "ray")

#: The grasp types.
GRASP_TYPES = ("pinch", "precision")


def chunk_seed(seed: int, object_name: str, chunk: int) -> int:
    """Return the seed of one work unit.

    Parameters
    ----------
    seed : int
        The dataset seed.
    object_name : str
        The object's name.
    chunk : int
        The chunk index within the object.

    Returns
    -------
    int
        A 62-bit seed (BLAKE2b of the three): the contact sampling seed of the chunk, and
        the solve seed of its first candidate (candidate ``i`` is solved with seed
        ``chunk_seed + i``).
    """
    digest = hashlib.blake2b(f"{seed}\x00{object_name}\x00{chunk}".encode(), digest_size=8)
    return int.from_bytes(digest.digest(), "little") >> (64 - _SEED_BITS)


@dataclass(frozen=True)
class DatasetSpec:
    """Everything that decides a dataset's rows (picklable: it travels to workers).

    Attributes
    ----------
    hand : Hand
        The hand.
    fingers : tuple of str
        One finger per contact; contact 0 is the opposing one (the thumb).
    grasp : tuple of str
        ``"pinch"`` or ``"precision"``, one per contact.
    per_object : int
        Candidate contact sets tried per object.
    chunk_size : int
        Candidate contact sets per work unit.
    seed : int
        The dataset seed.
    options : SolveOptions
        Solver settings.
    friction : float
        Coulomb friction coefficient of the contact sampling and its quality.
    samples : int
        Surface points sampled per chunk to form contact sets from.
    check_collisions : bool
        Check every grasp for collisions of the hand with the object and with itself.
    avoid_collisions : bool
        Let the solver push the hand out of the object (needs `check_collisions`).
    keep_colliding : bool
        Write colliding grasps as rows too (``collision_free`` False); else only
        collision-free ones (needs `check_collisions`).
    simulate : bool
        Test every row's grasp in MuJoCo and add its verdict as columns
        (:data:`~pinchgrasp.dataset.schema.SIMULATION_COLUMNS`; the ``sim`` extra).
    """

    hand: Hand
    fingers: tuple[str, ...]
    grasp: tuple[str, ...]
    per_object: int
    chunk_size: int
    seed: int
    options: SolveOptions
    friction: float = 0.5
    samples: int = 2000
    check_collisions: bool = True
    avoid_collisions: bool = True
    keep_colliding: bool = False
    simulate: bool = False

    def __post_init__(self) -> None:
        """Check the numbers (the solver checks fingers and grasp types)."""
        if len(self.fingers) < 2:
            raise OptionError(f"a dataset grasp needs at least two fingers, got {self.fingers}")
        if len(self.grasp) != len(self.fingers):
            raise OptionError(
                f"{len(self.grasp)} grasp types for {len(self.fingers)} fingers: {self.grasp}"
            )
        if self.per_object < 1 or self.chunk_size < 1 or self.samples < 1:
            raise OptionError(
                "per_object, chunk_size and samples must be at least 1, got "
                f"{self.per_object}, {self.chunk_size}, {self.samples}"
            )
        if not 0 <= self.seed < 2**_SEED_BITS:
            raise OptionError(f"seed must be in [0, 2**{_SEED_BITS}), got {self.seed}")
        if not self.friction >= 0.0:
            raise OptionError(f"friction must be >= 0, got {self.friction}")
        if (self.avoid_collisions or self.keep_colliding) and not self.check_collisions:
            raise OptionError("avoid_collisions and keep_colliding need check_collisions")

    @property
    def chunks_per_object(self) -> int:
        """Work units per object."""
        return -(-self.per_object // self.chunk_size)

    def identity(self) -> dict[str, Any]:
        """Return a JSON-able record of every setting the rows depend on.

        A resumed run must have the same identity as the run that wrote the chunks
        already on disk (the hand by a hash of its URDF text and its finger specs).
        """
        specs = [
            [s.name, s.link, [list(s.segment[0]), list(s.segment[1])], list(s.pad), s.radius]
            for s in self.hand.finger_specs
        ]
        hand_hash = hashlib.sha256(self.hand.urdf_text.encode())
        hand_hash.update(json.dumps(specs).encode())
        return {
            "format": FORMAT_VERSION,
            "pinchgrasp": __version__,
            "hand": self.hand.name,
            "hand_sha256": hand_hash.hexdigest(),
            "fingers": list(self.fingers),
            "grasp": list(self.grasp),
            "per_object": self.per_object,
            "chunk_size": self.chunk_size,
            "seed": self.seed,
            "options": repr(self.options),
            "friction": self.friction,
            "samples": self.samples,
            "check_collisions": self.check_collisions,
            "avoid_collisions": self.avoid_collisions,
            "keep_colliding": self.keep_colliding,
            "simulate": self.simulate,
        }


@dataclass(frozen=True)
class WorkUnit:
    """One chunk of one object: the unit of work, of writing and of resuming.

    Attributes
    ----------
    source : ObjectSource
        The object.
    chunk : int
        Chunk index within the object.
    count : int
        Candidate contact sets of this chunk (``chunk_size``, less for the last chunk).
    seed : int
        :func:`chunk_seed` of the unit.
    """

    source: ObjectSource
    chunk: int
    count: int
    seed: int

    @property
    def key(self) -> tuple[str, int]:
        """``(object name, chunk index)``."""
        return self.source.name, self.chunk


def plan_units(spec: DatasetSpec, sources: Sequence[ObjectSource]) -> list[WorkUnit]:
    """Return every work unit of the dataset, object by object, chunks in order."""
    units = []
    for source in sources:
        for chunk in range(spec.chunks_per_object):
            count = min(spec.chunk_size, spec.per_object - chunk * spec.chunk_size)
            units.append(WorkUnit(source, chunk, count, chunk_seed(spec.seed, source.name, chunk)))
    return units
