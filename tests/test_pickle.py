"""Pickling of hands, finger specs, options and solutions: round trips solve identically."""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import pickle
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

from conftest import DATA, THIRD_PARTY

FINGERS = ["thumb", "index"]


def _problems(hand: pg.Hand, fingers: list[str], count: int) -> list[dict]:
    return [pg.generate_problem(hand, fingers, "pinch", seed=s) for s in range(count)]


def _solutions(hand: pg.Hand, problems: list[dict], **kwargs: object) -> list[dict]:
    out = []
    for seed, p in enumerate(problems):
        sol = pg.solve(hand, p["points"], p["normals"], fingers=p["fingers"], seed=seed, **kwargs)
        out.append(sol.to_dict())
    return out


def _round_trip(obj: object) -> object:
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def test_builtin_hand_travels_by_name_and_solves_identically(dlr: pg.Hand) -> None:
    data = pickle.dumps(dlr)
    assert b"<robot" not in data  # by name, not by text
    assert len(data) < 200
    hand = pickle.loads(data)
    assert isinstance(hand, pg.Hand)
    assert hand.urdf_text == dlr.urdf_text
    assert hand.finger_specs == dlr.finger_specs
    problems = _problems(dlr, FINGERS, 8)
    assert _solutions(hand, problems) == _solutions(dlr, problems)


def test_builtin_text_with_other_specs_keeps_its_specs(dlr: pg.Hand) -> None:
    specs = [
        pg.FingerSpec(s.name, s.link, s.segment, s.pad, s.radius * 0.5) for s in dlr.finger_specs
    ]
    hand = pg.Hand.from_urdf_string(dlr.urdf_text, specs)
    data = pickle.dumps(hand)
    assert b"<robot" in data  # not mistaken for the built-in
    back = pickle.loads(data)
    assert [s.radius for s in back.finger_specs] == [s.radius for s in specs]
    problems = _problems(dlr, FINGERS, 6)
    assert _solutions(back, problems) == _solutions(hand, problems)
    assert _solutions(back, problems) != _solutions(dlr, problems)


def test_urdf_text_hand_round_trip(dlr: pg.Hand) -> None:
    text = dlr.urdf_text.replace('name="dlr_hand2"', 'name="dlr_copy"', 1)
    assert text != dlr.urdf_text
    hand = pg.Hand.from_urdf_string(text, dlr.finger_specs)
    back = _round_trip(hand)
    assert isinstance(back, pg.Hand)
    assert back.name == hand.name != dlr.name
    assert back.urdf_text == text
    assert back.urdf_path is None
    problems = _problems(dlr, FINGERS, 6)
    assert _solutions(back, problems) == _solutions(hand, problems)


def test_file_hand_keeps_its_path_while_the_file_holds_the_text(
    shared_hands: Path, tmp_path: Path
) -> None:
    spec = next(h for h in THIRD_PARTY if h.key == "allegro")
    urdf = tmp_path / "hand.urdf"
    shutil.copy(shared_hands / spec.urdf, urdf)
    hand = pg.Hand.from_urdf(urdf, sidecar=DATA / "hands" / spec.sidecar)
    data = pickle.dumps(hand)
    same = pickle.loads(data)
    assert same.urdf_path == hand.urdf_path == str(urdf)
    fingers = hand.finger_names[:3]
    problems = _problems(hand, fingers, 6)
    assert _solutions(same, problems) == _solutions(hand, problems)
    urdf.write_text("<robot name='other'/>", encoding="utf-8")  # the file changed: use the text
    moved = pickle.loads(data)
    assert moved.urdf_path is None
    assert moved.urdf_text == hand.urdf_text
    assert _solutions(moved, problems) == _solutions(hand, problems)


def test_finger_spec_round_trip(dlr: pg.Hand) -> None:
    for spec in dlr.finger_specs:
        back = _round_trip(spec)
        assert isinstance(back, pg.FingerSpec)
        assert back == spec
        assert (back.name, back.link, back.segment, back.pad, back.radius) == (
            spec.name,
            spec.link,
            spec.segment,
            spec.pad,
            spec.radius,
        )


def _option_fields(options: pg.SolveOptions) -> dict[str, object]:
    """The keyword arguments a pickle of `options` rebuilds it from."""
    _, (cls, args, fields) = options.__reduce__()
    assert cls is pg.SolveOptions and args == ()
    assert isinstance(fields, dict)
    return fields


def test_option_fields_cover_the_repr() -> None:
    names = re.findall(r"(\w+)=", repr(pg.SolveOptions()))
    assert tuple(_option_fields(pg.SolveOptions())) == tuple(names)


def test_solve_options_round_trip_every_field(dlr: pg.Hand) -> None:
    options = pg.SolveOptions(
        position_tolerance=2e-3,
        orientation_tolerance=0.03,
        precision_max_axis_dot=-0.1,
        pad_max_dot=-0.05,
        direction_margin=0.2,
        precheck_reach=False,
        max_restarts=7,
        max_iterations=55,
        abandon_error=4.0,
        stage_iterations=30,
        max_stages=7,
        penalty_initial=2.0,
        penalty_growth=8.0,
        sharpness_initial=12.0,
        sharpness_growth=2.5,
        exponent_cap=25.0,
        lambda_initial=2e-3,
        time_budget=5.0,
        objective={"joint_margin": 1.0, "force": 0.5},
        refine_iterations=70,
        objective_starts=2,
    )
    default = repr(pg.SolveOptions())
    for name in _option_fields(options):  # every field differs from its default
        assert f"{name}={getattr(options, name)!r}" not in default, name
    back = _round_trip(options)
    assert isinstance(back, pg.SolveOptions)
    assert back == options
    assert repr(back) == repr(options)
    problems = _problems(dlr, FINGERS, 4)
    assert _solutions(dlr, problems, options=back) == _solutions(dlr, problems, options=options)


def test_solution_round_trip_and_reuse_as_initial(dlr: pg.Hand) -> None:
    for seed, p in enumerate(_problems(dlr, FINGERS, 6)):
        sol = pg.solve(dlr, p["points"], p["normals"], fingers=p["fingers"], seed=seed)
        back = _round_trip(sol)
        assert isinstance(back, pg.Solution)
        assert back.to_dict() == sol.to_dict()
        np.testing.assert_array_equal(back.wrist, sol.wrist)
        again = [
            pg.solve(dlr, p["points"], p["normals"], fingers=p["fingers"], initial=s, seed=1)
            for s in (sol, back)
        ]
        assert again[0].to_dict() == again[1].to_dict()


def _check_names_and_reason(
    hand: pg.Hand, sol: pg.Solution, fingers: list[str], tol: float
) -> None:
    """The joint names, finger names and reason of ``sol`` against what they are read from."""
    assert list(sol.joints) == hand.joint_names
    assert {name for name, *_ in sol.limit_violations} <= set(hand.joint_names)
    assert sol.fingers == fingers == [c.finger for c in sol.contacts]
    if sol.feasible:
        assert sol.reason == "verified"
        return
    assert sol.reason.endswith(f"stopped: {sol.termination}"), sol.reason
    for i, c in enumerate(sol.contacts):
        quoted = f"contact {i} ({c.finger}): position error {c.position_error * 1e3:.2f} mm"
        assert (f"{quoted} > {tol * 1e3:.2f} mm;" in sol.reason) == (not c.position_ok)


def test_names_and_reason_of_fresh_batch_and_round_tripped_solutions(dlr: pg.Hand) -> None:
    # Joint names and the reason of an infeasible answer are read from the hand and the core's
    # answer when asked for; each way of getting a Solution must give the same text.
    fingers = ["thumb", "index", "middle"]
    tight = pg.SolveOptions(position_tolerance=2e-4, max_restarts=0)  # quoted in the reason
    runs: list[tuple[dict, pg.SolveOptions | None, float]] = []
    for seed in range(4):
        reachable = pg.generate_problem(dlr, fingers, "pinch", seed=seed)
        far = pg.generate_problem(dlr, fingers, "pinch", seed=seed, reachable=False)
        runs += [(reachable, None, 1e-3), (reachable, tight, 2e-4), (far, tight, 2e-4)]
    reasons = set()
    for seed, (p, options, tol) in enumerate(runs):
        args = (dlr, p["points"], p["normals"])
        first = pg.solve(*args, fingers=fingers, seed=seed, options=options)
        # to_dict() first on one fresh solution, the attributes first on another.
        d = pg.solve(*args, fingers=fingers, seed=seed, options=options).to_dict()
        batch = pg.solve_batch(
            dlr, p["points"][None], p["normals"][None], fingers=fingers, seed=seed,
            options=options,
        )  # fmt: skip
        _check_names_and_reason(dlr, first, fingers, tol)
        for other in (_round_trip(first), pg.Solution.from_dict(d), batch[0]):
            assert isinstance(other, pg.Solution)
            _check_names_and_reason(dlr, other, fingers, tol)
            assert other.reason == first.reason == d["reason"]
            assert other.joints == first.joints == d["joints"]
            assert other.to_dict() == d
        assert first.reason == first.reason  # a second read gives the same text
        assert list(batch.joint_names) == dlr.joint_names
        reasons.add(first.reason)
    assert "verified" in reasons and len(reasons) > 2  # both kinds were checked


def test_contact_reports_round_trip(dlr: pg.Hand) -> None:
    for grasp in ("pinch", "precision"):
        p = pg.generate_problem(dlr, FINGERS, grasp, seed=3)
        sol = pg.solve(dlr, p["points"], p["normals"], fingers=p["fingers"], grasp=grasp)
        back = _round_trip(sol.contacts)
        assert isinstance(back, list)
        fields = ["finger", "grasp", "position_error", "axis_dot", "pad_dot", "slide", "ok"]
        fields += ["position_ok", "orientation_ok", "pad_ok"]
        for a, b in zip(back, sol.contacts):
            assert isinstance(a, pg.ContactReport)
            assert [getattr(a, f) for f in fields] == [getattr(b, f) for f in fields]


def test_errors_round_trip() -> None:
    for cls in (pg.ShapeError, pg.UnknownNameError, pg.HandFileError, pg.OptionError):
        back = _round_trip(cls("message"))
        assert type(back) is cls
        assert str(back) == "message"


def _solve_in_child(hand: pg.Hand, problem: dict, options: pg.SolveOptions) -> pg.Solution:
    return pg.solve(
        hand, problem["points"], problem["normals"], fingers=problem["fingers"], options=options
    )


def test_a_spawned_process_solves_identically(dlr: pg.Hand) -> None:
    problem = pg.generate_problem(dlr, FINGERS, "pinch", seed=5)
    options = pg.SolveOptions(max_restarts=5)
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: nothing shared
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool:
        remote = pool.submit(_solve_in_child, dlr, problem, options).result(timeout=60)
    assert isinstance(remote, pg.Solution)
    assert remote.to_dict() == _solve_in_child(dlr, problem, options).to_dict()


def test_cloudpickle_uses_the_reducers(dlr: pg.Hand) -> None:
    cloudpickle = pytest.importorskip("ray.cloudpickle")
    hand = cloudpickle.loads(cloudpickle.dumps(dlr))
    assert hand.finger_specs == dlr.finger_specs
    opts = cloudpickle.loads(cloudpickle.dumps(pg.SolveOptions(max_restarts=2)))
    assert opts == pg.SolveOptions(max_restarts=2)


def test_mesh_round_trip() -> None:
    mesh_module = pytest.importorskip("pinchgrasp.mesh")
    vertices = np.array([[0.0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]])
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    mesh = mesh_module.Mesh(vertices, faces, name="tetra")
    back = _round_trip(mesh)
    assert back.name == "tetra"
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.faces, mesh.faces)
