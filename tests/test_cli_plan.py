"""`pinchgrasp plan`, `solve` and `bench` end to end, on a YCB scan and the examples."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg
from pinchgrasp.cli import main
from pinchgrasp.planning.result_json import problem_schema, schema

from conftest import check_solution, shared_dir

jsonschema = pytest.importorskip("jsonschema")
trimesh = pytest.importorskip("trimesh")

#: A flat box scan (paper figure 13 stands in: the phone).
YCB_OBJECT = "026_sponge"


@pytest.fixture(scope="module")
def ycb_mesh_path() -> Path:
    path = shared_dir() / "assets" / "objects" / "ycb" / YCB_OBJECT / "textured.obj"
    if not path.is_file():
        pytest.skip(f"YCB mesh not found at {path} (set PINCHGRASP_SHARED; CI provides it)")
    return path


@pytest.fixture(scope="module")
def planned(ycb_mesh_path: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("plan")
    files = {"json": out / "r.json", "png": out / "r.png", "html": out / "r.html"}
    status = main(
        [
            "plan",
            str(ycb_mesh_path),
            "--hand",
            "dlr2",
            "--fingers",
            "thumb,index",
            "--grasp",
            "pinch",
            "--top",
            "3",
            "--candidates",
            "12",
            "--seed",
            "3",
            "--no-progress",
            "--out",
            str(files["json"]),
            "--render",
            str(files["png"]),
            "--html",
            str(files["html"]),
        ]
    )
    assert status == 0
    return files


def test_plan_writes_a_result_that_validates(planned: dict[str, Path]) -> None:
    doc = json.loads(planned["json"].read_text())
    jsonschema.validate(doc, schema())
    assert doc["kind"] == "plan" and doc["units"] == "m, rad"
    assert doc["metadata"]["seed"] == 3 and doc["metadata"]["hand"]["source"] == "dlr2"
    assert 1 <= len(doc["grasps"]) <= 3
    assert [g["rank"] for g in doc["grasps"]] == list(range(len(doc["grasps"])))
    assert planned["png"].stat().st_size > 10_000
    html = planned["html"].read_text()
    # Offline: no script is loaded from anywhere; plotly.js is embedded.
    assert re.search(r"<script[^>]*\bsrc=", html) is None
    assert len(html) > 1_000_000 and "Plotly.newPlot" in html


def test_every_reported_contact_lies_on_the_mesh(
    planned: dict[str, Path], ycb_mesh_path: Path
) -> None:
    doc = json.loads(planned["json"].read_text())
    tm = trimesh.load(ycb_mesh_path, force="mesh")
    points = np.array([c["point_object"] for g in doc["grasps"] for c in g["contacts"]])
    _, distance, _ = trimesh.proximity.closest_point(tm, points)
    assert distance.max() <= 1e-3, distance.max()
    pose = np.array(doc["metadata"]["object"]["pose"])
    world = np.array([c["point"] for g in doc["grasps"] for c in g["contacts"]])
    np.testing.assert_allclose(world, points @ pose[:3, :3].T + pose[:3, 3], atol=1e-12)


def test_every_reported_configuration_verifies(planned: dict[str, Path]) -> None:
    doc = json.loads(planned["json"].read_text())
    hand = pg.Hand.dlr_hand2()
    for g in doc["grasps"]:
        assert g["feasible"] and g["reason"] == "verified"
        sol = pg.Solution.from_dict(g["solution"])
        points = np.array([c["point"] for c in g["contacts"]])
        normals = np.array([c["normal"] for c in g["contacts"]])
        fingers = [c["finger"] for c in g["contacts"]]
        # Independent FK re-check of the reported configuration (tests/conftest.py).
        check_solution(hand, sol, points, normals, fingers, [c["grasp"] for c in g["contacts"]])
        assert set(g["joints"]) == set(hand.joint_names)
        np.testing.assert_allclose(np.array(g["wrist"]["matrix"]), sol.wrist)


def test_plan_is_reproducible_by_seed(ycb_mesh_path: Path, tmp_path: Path) -> None:
    def run(seed: int, name: str) -> list[object]:
        out = tmp_path / name
        args = ["plan", str(ycb_mesh_path), "--candidates", "8", "--top", "2"]
        assert main([*args, "--seed", str(seed), "--no-progress", "--out", str(out)]) == 0
        return [g["contacts"] for g in json.loads(out.read_text())["grasps"]]

    assert run(5, "a.json") == run(5, "b.json")
    assert run(5, "a.json") != run(6, "c.json")


def test_plan_on_an_example_by_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "pen.json"
    assert main(["plan", "pen", "--candidates", "6", "--no-progress", "--out", str(out)]) == 0
    assert "dlr_hand2 on pen" in capsys.readouterr().out
    assert json.loads(out.read_text())["metadata"]["object"]["name"] == "pen"


def test_plan_reports_the_deepest_depths_when_asked(tmp_path: Path) -> None:
    """``--collision-depth deepest``: the same grasps, no collision depth shallower (checked
    only, so that some collide)."""
    runs = {}
    for mode in ("first", "deepest"):
        out = tmp_path / f"{mode}.json"
        argv = ["plan", "phone", "--candidates", "8", "--top", "8", "--seed", "3", "--check-only"]
        assert main([*argv, "--collision-depth", mode, "--no-progress", "--out", str(out)]) == 0
        runs[mode] = json.loads(out.read_text())["grasps"]
    depths = {
        m: [[c["depth"] for c in g["collision"]["collisions"]] for g in r] for m, r in runs.items()
    }
    assert len(depths["first"]) == len(depths["deepest"]) > 0
    assert sum(map(len, depths["first"])) > 0, "no grasp collides: nothing was compared"
    for a, b in zip(depths["first"], depths["deepest"]):
        assert len(a) == len(b) and all(y >= x for x, y in zip(a, b))


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["plan", "no_such_mesh.obj"], "no_such_mesh.obj"),
        (["plan", "pen", "--hand", "no_such_hand"], "no_such_hand"),
        (["plan", "pen", "--fingers", "thumb,pinky"], "pinky"),
        (["plan", "pen", "--fingers", "thumb"], "2 to 5 fingers"),
        (["plan", "pen", "--grasp", "squeeze"], "squeeze"),
        (["solve", "no_such_problem.json"], "no_such_problem.json"),
    ],
)
def test_bad_input_is_named_without_a_traceback(
    args: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_solve_names_only_the_missing_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _problem(tmp_path, {"hand": "dlr2", "points": [[0, 0, 0.1]]})
    assert main(["solve", str(path)]) == 2
    err = capsys.readouterr().err
    assert "missing 'normals'" in err and "'points'" not in err, err


def test_a_malformed_mesh_file_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.ply"
    bad.write_text("garbage\n")
    assert main(["plan", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("pinchgrasp plan: error: ") and "malformed PLY" in err
    assert err.count("\n") == 1, err


def test_a_message_of_several_lines_is_printed_on_one(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def fail(args: object) -> int:
        raise pg.MeshError("first line\n\tsecond line\n")

    monkeypatch.setattr("pinchgrasp.commands.plan.run", fail)
    assert main(["plan", "pen"]) == 2
    assert capsys.readouterr().err == "pinchgrasp plan: error: first line; second line\n"


def _problem(tmp_path: Path, doc: dict[str, object]) -> Path:
    path = tmp_path / "problem.json"
    path.write_text(json.dumps(doc))
    return path


def test_solve_a_problem_file(tmp_path: Path) -> None:
    hand = pg.Hand.dlr_hand2()
    problems = [pg.generate_problem(hand, ["thumb", "index"], seed=s) for s in (1, 2)]
    doc = {
        "hand": "dlr2",
        "grasp": "pinch",
        "seed": 4,
        "problems": [
            {
                "fingers": p["fingers"],
                "points": p["points"].tolist(),
                "normals": p["normals"].tolist(),
            }
            for p in problems
        ],
    }
    jsonschema.validate(doc, problem_schema())
    out = tmp_path / "result.json"
    assert main(["solve", str(_problem(tmp_path, doc)), "--out", str(out), "--no-progress"]) == 0
    result = json.loads(out.read_text())
    jsonschema.validate(result, schema())
    assert result["kind"] == "solve" and len(result["grasps"]) == 2
    for entry, p in zip(result["grasps"], problems):
        sol = pg.Solution.from_dict(entry["solution"])
        check_solution(hand, sol, p["points"], p["normals"], p["fingers"], p["grasp"])
        assert entry["seed"] == 4 + entry["rank"]


def test_solve_names_the_bad_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _problem(tmp_path, {"hand": "dlr2", "points": [[0, 0, 0]], "normalz": [[1, 0, 0]]})
    assert main(["solve", str(path)]) == 2
    err = capsys.readouterr().err
    assert "normalz" in err and str(path) in err


def test_bench_prints_rates(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--problems", "20", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "problems/s" in out and "median" in out and "p90" in out
    assert "benchmarks/run.py" in out


def _phone_problem(tmp_path: Path, count: int) -> Path:
    """Thumb-index pinches of the ``phone`` example's contact sets, the phone as object."""
    from pinchgrasp.examples import example_mesh
    from pinchgrasp.planning.contacts import candidate_contact_sets

    sets = candidate_contact_sets(example_mesh("phone"), 2, count, seed=3)
    doc = {
        "hand": "dlr2",
        "grasp": "pinch",
        "fingers": ["thumb", "index"],
        "object": {"mesh": "phone"},
        "problems": [
            {"points": p.tolist(), "normals": n.tolist()} for p, n in zip(sets.points, sets.normals)
        ],
    }
    jsonschema.validate(doc, problem_schema())
    return _problem(tmp_path, doc)


def test_solve_avoids_collisions_and_reports_deepest_depths_when_asked(tmp_path: Path) -> None:
    """``solve`` with an object avoids collisions by default (``--avoid-collisions`` says the
    same), finding more collision-free answers than ``--check-only``; ``--collision-depth
    deepest`` keeps the answers and makes no depth shallower."""
    path = _phone_problem(tmp_path, 8)
    runs = {}
    for name, flags in {
        "check": ["--check-only"],
        "deepest": ["--check-only", "--collision-depth", "deepest"],
        "avoid": ["--avoid-collisions"],
        "default": [],
    }.items():
        out = tmp_path / f"{name}.json"
        status = main(["solve", str(path), *flags, "--no-progress", "--out", str(out)])
        assert status in (0, 1)
        result = json.loads(out.read_text())
        jsonschema.validate(result, schema())
        runs[name] = result["grasps"]
    free = {k: sum(bool(g["collision"]["free"]) for g in v) for k, v in runs.items()}
    assert free["check"] < len(runs["check"]), "every check-only answer is free: nothing compared"
    assert free["avoid"] > free["check"]
    assert all(g["solution"]["feasible"] for g in runs["avoid"])
    assert runs["default"] == runs["avoid"]
    deeper = 0
    for a, b in zip(runs["check"], runs["deepest"]):
        assert a["solution"]["joints"] == b["solution"]["joints"]
        da = [c["depth"] for c in a["collision"]["collisions"]]
        db = [c["depth"] for c in b["collision"]["collisions"]]
        assert len(da) == len(db) and all(y >= x for x, y in zip(da, db))
        deeper += sum(y > x for x, y in zip(da, db))
    assert deeper > 0, "no depth changed: the deepest were not asked for"


@pytest.mark.parametrize(
    "flags", [["--avoid-collisions"], ["--check-only"], ["--collision-depth", "first"]]
)
def test_solve_collision_flags_need_an_object(
    tmp_path: Path, flags: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    hand = pg.Hand.dlr_hand2()
    p = pg.generate_problem(hand, ["thumb", "index"], seed=1)
    doc = {"hand": "dlr2", "points": p["points"].tolist(), "normals": p["normals"].tolist()}
    assert main(["solve", str(_problem(tmp_path, doc)), *flags, "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert flags[0] in err and "'object'" in err and "Traceback" not in err


def test_plan_avoids_collisions_by_default_and_says_so_per_stage(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """With no flag, the hand avoids the object: the top grasp is collision free, the
    summary line counts every stage, and ``--avoid-collisions`` gives the same answer."""
    runs = {}
    for name, flags in {"default": [], "avoid": ["--avoid-collisions"]}.items():
        out = tmp_path / f"{name}.json"
        argv = ["plan", "phone", "--candidates", "8", "--top", "3", "--seed", "3", *flags]
        assert main([*argv, "--no-progress", "--out", str(out)]) == 0
        runs[name] = json.loads(out.read_text())["grasps"]
        line = capsys.readouterr().out.splitlines()[0]
        assert re.search(
            r"\d+ contact sets, \d+ force closure, \d+ verified, \d+ collision free "
            r"\(collisions avoided\)",
            line,
        ), line
    assert runs["default"] == runs["avoid"]
    assert runs["default"][0]["collision"]["free"] is True


def test_plan_refuses_both_collision_modes(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["plan", "pen", "--avoid-collisions", "--check-only", "--no-progress"])
    assert exit_info.value.code == 2
    assert "not allowed with" in capsys.readouterr().err
