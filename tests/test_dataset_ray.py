"""pinchgrasp.dataset on a local Ray cluster: the same rows as local, lost workers, resume."""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from dataset_helpers import FINGERS, make_objects, rows

pytest.importorskip("pyarrow")
pytest.importorskip("trimesh")
pytest.importorskip("scipy")
ray = pytest.importorskip("ray")

from pinchgrasp.dataset import DatasetReport, build_dataset  # noqa: E402

PER_OBJECT = 12
CHUNK = 3  # 4 chunks per object, 12 tasks

#: Process title of a Ray worker while it runs a dataset task.
TASK_TITLE = b"ray::_ray_chunk"


@pytest.fixture(scope="module")
def cluster() -> Iterator[None]:
    """A local two-CPU Ray cluster for this module."""
    if ray.is_initialized():
        ray.shutdown()
    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def objects(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_objects(tmp_path_factory.mktemp("objects"))


@pytest.fixture(scope="module")
def local(objects: Path, tmp_path_factory: pytest.TempPathFactory) -> list[dict]:
    out = tmp_path_factory.mktemp("local") / "grasps.parquet"
    assert _build(objects, out, engine="local").complete
    data = rows(out)
    assert data
    return data


def _build(objects: Path, out: Path, **kwargs: object) -> DatasetReport:
    args: dict = {"per_object": PER_OBJECT, "chunk_size": CHUNK, "out": out, "progress": False}
    args.update({"check_collisions": False}, **kwargs)  # no check: fast, many rows
    return build_dataset(objects, "dlr2", FINGERS, **args)


def test_without_a_cluster_ray_starts_one_and_stops_it(
    objects: Path, local: list[dict], tmp_path: Path
) -> None:
    """The command line's default: no address, Ray not initialised (first test of the module)."""
    if ray.is_initialized():
        pytest.skip("Ray was initialised by an earlier test")
    report = _build(objects, tmp_path / "own", engine="ray")
    assert report.complete
    assert not ray.is_initialized()  # the cluster it started is shut down again
    assert rows(tmp_path / "own") == local


def test_ray_writes_the_same_rows_as_local(
    cluster: None, objects: Path, local: list[dict], tmp_path: Path
) -> None:
    report = _build(objects, tmp_path / "ray", engine="ray")
    assert report.complete and report.engine == "ray"
    assert report.chunks_written == 3 * PER_OBJECT // CHUNK
    assert rows(tmp_path / "ray") == local


def _task_workers() -> list[int]:
    """Pids of the Ray workers running a dataset task now (their process title says so)."""
    pids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    if f.read().startswith(TASK_TITLE):
                        pids.append(int(entry))
            except OSError:
                continue
    return pids


def test_a_killed_worker_loses_no_chunk(
    cluster: None, objects: Path, local: list[dict], tmp_path: Path
) -> None:
    killed: list[int] = []
    done = threading.Event()

    def kill_one_worker() -> None:
        while not done.is_set() and not killed:
            for pid in _task_workers():
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                break
            time.sleep(0.002)

    killer = threading.Thread(target=kill_one_worker)
    killer.start()
    try:
        report = _build(objects, tmp_path / "killed", engine="ray", max_retries=2)
    finally:
        done.set()
        killer.join()
    assert killed, "no dataset task was seen running: nothing was killed"
    assert report.complete
    assert rows(tmp_path / "killed") == local


def test_ray_resumes_a_local_run(
    cluster: None, objects: Path, local: list[dict], tmp_path: Path
) -> None:
    out = tmp_path / "mixed"
    first = _build(objects, out, engine="local", max_chunks=5)
    second = _build(objects, out, engine="ray")
    assert (second.chunks_skipped, second.complete) == (5, True)
    assert first.grasps + second.grasps == second.rows == len(local)
    assert rows(out) == local


def test_ray_checks_collisions_as_local_does(cluster: None, objects: Path, tmp_path: Path) -> None:
    checked = {"check_collisions": True, "avoid_collisions": False}  # so that some collide
    on_ray = _build(objects, tmp_path / "ray", engine="ray", **checked)
    here = _build(objects, tmp_path / "local", engine="local", **checked)
    assert on_ray.collisions_checked and here.collisions_checked
    counts = [(r.candidates, r.feasible, r.colliding, r.grasps) for r in (on_ray, here)]
    assert counts[0] == counts[1]
    assert counts[0][0] == 3 * PER_OBJECT and counts[0][2] > 0  # the check did reject some
    assert rows(tmp_path / "ray") == rows(tmp_path / "local")
