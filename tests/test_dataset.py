"""pinchgrasp.dataset with the local engine: objects, seeds, rows, chunks, resume, CLI."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from dataset_helpers import FINGERS, box, check_row_reproduces, make_objects, rows, write_obj

import pinchgrasp as pg

pytest.importorskip("pyarrow")
pytest.importorskip("trimesh")
pytest.importorskip("scipy")

import pyarrow.parquet as pq  # noqa: E402

from pinchgrasp.dataset import (  # noqa: E402
    DatasetReport,
    build_dataset,
    chunk_seed,
    find_objects,
    read_dataset,
)
from pinchgrasp.dataset.store import MANIFEST  # noqa: E402
from pinchgrasp.mesh import Mesh  # noqa: E402
from pinchgrasp.planning.contacts import candidate_contact_sets  # noqa: E402
from pinchgrasp.planning.pipeline import pipeline_options  # noqa: E402

PER_OBJECT = 10
CHUNK = 4  # 3 chunks per object: 4, 4, 2 candidates


@pytest.fixture(scope="module")
def objects(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_objects(tmp_path_factory.mktemp("objects"))


@pytest.fixture(scope="module")
def reference(objects: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One uninterrupted local run that the other tests compare against."""
    out = tmp_path_factory.mktemp("reference") / "grasps.parquet"
    report = _build(objects, out)
    assert report.complete
    return out


def _build(objects: Path, out: Path, **kwargs: object) -> DatasetReport:
    """Build without collision checks (fast, many rows) unless asked for."""
    args: dict = {"per_object": PER_OBJECT, "chunk_size": CHUNK, "out": out, "progress": False}
    args.update({"check_collisions": False}, **kwargs)
    return build_dataset(objects, pg.Hand.dlr_hand2(), FINGERS, **args)


# Objects and seeds -----------------------------------------------------------------------


def test_objects_are_named_by_ycb_folder_or_stem(tmp_path: Path) -> None:
    make_objects(tmp_path)
    write_obj(tmp_path / "sub" / "other.obj", box((0.03, 0.03, 0.03)))
    (tmp_path / "notes.txt").write_text("not a mesh")
    found = find_objects(tmp_path)
    assert [s.name for s in found] == ["001_box", "002_can", "cube", "other"]
    assert found[0].path == tmp_path / "001_box" / "textured.obj"
    assert [s.name for s in find_objects([tmp_path / "cube.obj"])] == ["cube"]


def test_bad_object_paths_are_refused(tmp_path: Path) -> None:
    with pytest.raises(pg.OptionError, match="not found"):
        find_objects(tmp_path / "missing")
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(pg.OptionError, match="not a mesh"):
        find_objects(tmp_path / "notes.txt")
    with pytest.raises(pg.OptionError, match="no mesh"):
        find_objects(tmp_path)
    write_obj(tmp_path / "a" / "box.obj", box((0.03, 0.03, 0.03)))
    write_obj(tmp_path / "b" / "box.obj", box((0.03, 0.03, 0.03)))
    with pytest.raises(pg.OptionError, match="same object name 'box'"):
        find_objects(tmp_path)


def test_chunk_seeds_depend_on_seed_object_and_chunk_only() -> None:
    base = chunk_seed(0, "001_box", 0)
    assert chunk_seed(0, "001_box", 0) == base
    others = {chunk_seed(1, "001_box", 0), chunk_seed(0, "002_can", 0), chunk_seed(0, "001_box", 1)}
    assert base not in others and len(others) == 3
    assert all(0 <= s < 2**62 for s in others | {base})


# Rows ------------------------------------------------------------------------------------


def test_rows_are_verified_grasps_that_solve_again(reference: Path, objects: Path) -> None:
    table = read_dataset(reference)
    data = table.to_pylist()
    assert data, "no verified grasp at all"
    names = {s.name for s in find_objects(objects)}
    assert {r["object"] for r in data} == names
    keys = [(r["object"], r["chunk"], r["candidate"]) for r in data]
    assert keys == sorted(keys) and len(set(keys)) == len(keys)
    hand = pg.Hand.dlr_hand2()
    for row in data:
        assert row["seed"] == chunk_seed(0, row["object"], row["chunk"]) + row["candidate"]
        assert row["fingers"] == FINGERS and row["grasp"] == ["pinch", "pinch"]
        assert 0 <= row["candidate"] < CHUNK
        assert set(row["joints"]) == set(hand.joint_names)
        assert all(e <= 1e-3 for e in row["position_error"])
        assert all(abs(d) <= 0.02 for d in row["axis_dot"])
        assert all(d < 0.0 for d in row["pad_dot"])
        normals = np.array(row["normals"])
        np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-9)
        wrist = np.array(row["wrist"]).reshape(4, 4)
        np.testing.assert_allclose(wrist[:3, :3] @ wrist[:3, :3].T, np.eye(3), atol=1e-9)
    for row in data[:: max(1, len(data) // 6)]:
        check_row_reproduces(hand, row)


def test_one_file_per_chunk_and_plain_parquet_reads_it(reference: Path) -> None:
    files = sorted(p.name for p in reference.glob("*.parquet"))
    expected = [f"{o}-c{c:06d}.parquet" for o in ("001_box", "002_can", "cube") for c in range(3)]
    assert files == expected
    assert (reference / MANIFEST).is_file()
    assert pq.read_table(reference).num_rows == read_dataset(reference).num_rows


def test_same_rows_whatever_the_thread_count(
    objects: Path, reference: Path, tmp_path: Path
) -> None:
    _build(objects, tmp_path / "one", threads=1)
    assert rows(tmp_path / "one") == rows(reference)


def test_another_seed_gives_other_rows(objects: Path, reference: Path, tmp_path: Path) -> None:
    _build(objects, tmp_path / "s1", seed=1)
    assert rows(tmp_path / "s1") != rows(reference)


def test_with_collision_checks_only_collision_free_grasps_are_kept(
    objects: Path, tmp_path: Path
) -> None:
    out = tmp_path / "checked"
    report = _build(objects, out, check_collisions=True, avoid_collisions=False)
    assert report.collisions_checked
    data = rows(out)
    assert all(r["collision_free"] is True for r in data)
    # the same units solved here, with the collision check, independently of the dataset code
    hand = pg.Hand.dlr_hand2()
    kept = feasible = 0
    for source in find_objects(objects):
        mesh = Mesh.load(source.path)
        for chunk in range(-(-PER_OBJECT // CHUNK)):
            seed = chunk_seed(0, source.name, chunk)
            count = min(CHUNK, PER_OBJECT - chunk * CHUNK)
            sets = candidate_contact_sets(mesh, 2, count, seed=seed)
            result = pg.solve_batch(
                hand, sets.points, sets.normals, fingers=FINGERS, seed=seed,
                obstacles=[(mesh, np.eye(4))],
            )  # fmt: skip
            for i, sol in enumerate(result.solutions):
                assert sol is not None
                feasible += sol.feasible
                if sol.feasible and sol.collision_free:
                    kept += 1
                    assert any(
                        (r["object"], r["chunk"], r["candidate"]) == (source.name, chunk, i)
                        for r in data
                    )
    assert (report.feasible, report.grasps, len(data)) == (feasible, kept, kept)
    assert report.colliding == feasible - kept
    assert report.candidates == 3 * PER_OBJECT


# Resume ----------------------------------------------------------------------------------


def test_resume_after_stopping_writes_no_duplicate_and_loses_no_row(
    objects: Path, reference: Path, tmp_path: Path
) -> None:
    out = tmp_path / "resumed"
    first = _build(objects, out, max_chunks=4)
    assert (first.chunks_written, first.complete) == (4, False)
    second = _build(objects, out, max_chunks=3)
    assert (second.chunks_skipped, second.chunks_written, second.complete) == (4, 3, False)
    last = _build(objects, out)
    assert (last.chunks_skipped, last.chunks_written, last.complete) == (7, 2, True)
    assert first.grasps + second.grasps + last.grasps == last.rows
    assert rows(out) == rows(reference)
    again = _build(objects, out)
    assert (again.chunks_written, again.grasps, again.rows) == (0, 0, last.rows)


def _chunk_files(out: Path) -> list[Path]:
    return [p for p in out.glob("*.parquet") if not p.name.startswith(".")]


def test_resume_after_a_kill(objects: Path, tmp_path: Path) -> None:
    """SIGKILL a run mid-way: the chunks on disk are whole, and a rerun completes the rest."""
    out = tmp_path / "killed"
    script = textwrap.dedent(
        f"""
        import pinchgrasp as pg
        from pinchgrasp.dataset import build_dataset
        build_dataset({str(objects)!r}, "dlr2", {FINGERS!r}, per_object={PER_OBJECT},
                      chunk_size=1, out={str(out)!r}, progress=False, check_collisions=False)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script])
    try:
        deadline = time.monotonic() + 60
        while len(_chunk_files(out)) < 3:
            assert proc.poll() is None, "the run ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.005)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    done = len(_chunk_files(out))
    assert 3 <= done < 3 * PER_OBJECT
    for path in _chunk_files(out):
        pq.read_table(path)  # every file under its final name is whole
    # the same dataset with chunk_size=1, computed in one go, for comparison
    _build(objects, tmp_path / "whole", chunk_size=1)
    report = _build(objects, out, chunk_size=1)
    assert report.chunks_skipped == done and report.complete
    assert not list(out.glob(".tmp-*"))
    assert rows(out) == rows(tmp_path / "whole")


def test_other_settings_on_an_existing_folder_are_refused(objects: Path, tmp_path: Path) -> None:
    out = tmp_path / "d"
    _build(objects, out, max_chunks=1)
    with pytest.raises(pg.OptionError, match="seed"):
        _build(objects, out, seed=5)
    with pytest.raises(pg.OptionError, match="per_object"):
        _build(objects, out, per_object=PER_OBJECT + 1)
    assert _build(objects, out).complete


# Bad input -------------------------------------------------------------------------------


def test_by_default_collisions_are_avoided_and_colliding_grasps_not_written(
    objects: Path, tmp_path: Path
) -> None:
    """No collision argument: the solver avoids the object, every row is collision free,
    and each row is the answer of an avoiding solve of its contacts with its seed."""
    out = tmp_path / "default"
    report = build_dataset(
        objects, pg.Hand.dlr_hand2(), FINGERS, per_object=PER_OBJECT, chunk_size=CHUNK,
        out=out, progress=False,
    )  # fmt: skip
    data = rows(out)
    assert report.collisions_checked and report.grasps == len(data) > 0
    assert all(r["collision_free"] is True for r in data)
    assert report.stages.collision_free == report.grasps
    hand = pg.Hand.dlr_hand2()
    meshes = {s.name: Mesh.load(s.path) for s in find_objects(objects)}
    for row in data[:6]:
        sol = pg.solve(
            hand, np.array(row["points"]), np.array(row["normals"]), fingers=row["fingers"],
            grasp=row["grasp"], seed=row["seed"], obstacles=[meshes[row["object"]]],
            avoid_collisions=True, options=pipeline_options(None),
        )  # fmt: skip
        assert sol.feasible and sol.collision_free is True
        np.testing.assert_array_equal(sol.wrist.reshape(16), row["wrist"])


def test_keep_colliding_writes_the_colliding_grasps_too(objects: Path, tmp_path: Path) -> None:
    """Checked only and ``keep_colliding``: every verified grasp is a row, the colliding
    ones marked; without it they are left out."""
    kept = _build(
        objects, tmp_path / "kept", check_collisions=True, avoid_collisions=False,
        keep_colliding=True,
    )  # fmt: skip
    dropped = _build(objects, tmp_path / "dropped", check_collisions=True, avoid_collisions=False)
    data = rows(tmp_path / "kept")
    assert kept.grasps == kept.feasible == len(data)
    assert sum(r["collision_free"] is False for r in data) == kept.colliding > 0
    assert dropped.grasps == kept.grasps - kept.colliding


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"engine": "spark"}, pg.OptionError),
        ({"per_object": 0}, pg.OptionError),
        ({"chunk_size": 0}, pg.OptionError),
        ({"seed": -1}, pg.OptionError),
        ({"fingers": ["thumb", "pinky"]}, pg.UnknownNameError),
        ({"fingers": ["thumb", "thumb"]}, pg.RepeatedFingerError),
        ({"fingers": ["thumb"]}, pg.OptionError),
        ({"grasp": "power"}, pg.UnknownNameError),
        ({"grasp": ["pinch"]}, pg.OptionError),
        ({"hand": "no_such_hand"}, pg.UnknownNameError),
        ({"avoid_collisions": True}, pg.OptionError),  # without the collision check
        ({"keep_colliding": True}, pg.OptionError),  # without the collision check
    ],
)
def test_bad_arguments_raise_the_package_errors(
    objects: Path, tmp_path: Path, kwargs: dict, error: type
) -> None:
    args = {"hand": "dlr2", "fingers": FINGERS, "out": tmp_path / "x", "progress": False}
    args["check_collisions"] = False
    args.update(kwargs)
    with pytest.raises(error):
        build_dataset(objects, **args)


def test_an_output_that_is_a_file_is_refused(objects: Path, tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    with pytest.raises(pg.OptionError, match="folder"):
        _build(objects, tmp_path / "file")


def test_a_broken_mesh_raises(tmp_path: Path) -> None:
    (tmp_path / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(pg.PinchGraspError):
        _build(tmp_path, tmp_path / "out")


# Command line ----------------------------------------------------------------------------


def _cli(argv: list[str]) -> int:
    from pinchgrasp.cli import main

    return main(argv)


def test_cli_builds_the_same_dataset(
    objects: Path, reference: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "cli.parquet"
    argv = ["dataset", "--objects", str(objects), "--hand", "dlr2", "--fingers", "thumb,index"]
    argv += ["--grasp", "pinch", "--per-object", str(PER_OBJECT), "--chunk-size", str(CHUNK)]
    argv += ["--out", str(out), "--seed", "0", "--no-progress", "--no-collisions"]
    assert _cli(argv) == 0
    assert "complete" in capsys.readouterr().out
    assert rows(out) == rows(reference)


def test_cli_reports_bad_input(
    objects: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["dataset", "--objects", str(objects), "--fingers", "thumb,pinky"]
    argv += ["--out", str(tmp_path / "o"), "--no-progress"]
    assert _cli(argv) == 2
    assert "pinky" in capsys.readouterr().err


def test_main_cli_has_the_dataset_subcommand(objects: Path, tmp_path: Path) -> None:
    from pinchgrasp.cli import main

    out = tmp_path / "main.parquet"
    argv = ["dataset", "--objects", str(objects / "cube.obj"), "--per-object", "2"]
    argv += ["--out", str(out), "--no-progress", "--no-collisions"]
    assert main(argv) == 0
    assert read_dataset(out).num_rows <= 2


def test_progress_bar_shows_grasps_per_second(
    objects: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("tqdm")
    report = _build(objects, tmp_path / "bar", progress=True)
    err = capsys.readouterr().err
    assert f"{3 * PER_OBJECT}/{3 * PER_OBJECT}" in err
    assert f"grasps={report.grasps}" in err and "grasps/s=" in err
