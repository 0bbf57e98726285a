"""Grasp datasets at scale: verified grasps over many object meshes, written to Parquet.

:func:`build_dataset` samples contact sets on every mesh of a folder, solves them in
batches, keeps the verified grasps and writes one row per grasp (schema in
:mod:`pinchgrasp.dataset.schema`) to a folder of Parquet files, one per work unit
(object, chunk), so that an interrupted run resumes where it stopped. The work runs in
this process (``engine="local"``) or as Ray tasks on a cluster (``engine="ray"``,
``pip install pinchgrasp[ray]``), with the same rows either way.

Frames: the object (mesh) frame ``O`` is the solve's world frame; ``H`` the hand (URDF
root link). Units: metres and radians.
"""

from pinchgrasp.dataset.build import DatasetReport, build_dataset
from pinchgrasp.dataset.objects import ObjectSource, find_objects
from pinchgrasp.dataset.plan import (
    DEFAULT_CHUNK_SIZE,
    DatasetSpec,
    WorkUnit,
    chunk_seed,
    plan_units,
)
from pinchgrasp.dataset.schema import grasp_schema
from pinchgrasp.dataset.store import read_dataset

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "DatasetReport",
    "DatasetSpec",
    "ObjectSource",
    "WorkUnit",
    "build_dataset",
    "chunk_seed",
    "find_objects",
    "grasp_schema",
    "plan_units",
    "read_dataset",
]
