"""Pickle support for the extension types, so that they travel to worker processes.

Importing this module registers reducers with :mod:`copyreg` for :class:`~pinchgrasp.Hand`,
:class:`~pinchgrasp.FingerSpec`, :class:`~pinchgrasp.SolveOptions`,
:class:`~pinchgrasp.Solution` and :class:`~pinchgrasp.ContactReport`. :mod:`pickle`,
:mod:`multiprocessing`, ``concurrent.futures`` and Ray (cloudpickle honours
``copyreg``) then send them by value:

- a hand by its URDF text and finger specs, never by pointer; a built-in hand whose URDF
  text and finger specs are those of :meth:`Hand.builtin` by its name alone. A hand read
  from a file keeps that path as a hint: the unpickled hand is read from the same path when
  that file still holds the same text (so relative mesh paths in the URDF keep resolving),
  and is built from the pickled text otherwise;
- a finger spec by its fields (link frame, metres);
- solver options by every field (``repr(SolveOptions())`` lists them);
- a solution by :meth:`Solution.to_dict` and :meth:`Solution.from_dict` (lossless);
- a contact report through a one-contact solution dict.

:class:`~pinchgrasp.BatchResult` is not picklable: send its solutions (a list) instead.
Unpickling checks nothing beyond what the constructors check, so, as with any pickle, load
only data you trust.

Examples
--------
>>> import pickle
>>> import pinchgrasp as pg
>>> import pinchgrasp.pickling
>>> hand = pickle.loads(pickle.dumps(pg.Hand.dlr_hand2()))
>>> hand.finger_names
['thumb', 'index', 'middle', 'ring']
"""

from __future__ import annotations

import copyreg
import functools
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pinchgrasp._core import ContactReport, FingerSpec, Hand, Solution, SolveOptions

__all__ = ["SOLVE_OPTION_FIELDS", "register"]

#: Every constructor argument of :class:`SolveOptions`, in ``repr`` order.
SOLVE_OPTION_FIELDS: tuple[str, ...] = (
    "position_tolerance",
    "orientation_tolerance",
    "precision_max_axis_dot",
    "pad_max_dot",
    "direction_margin",
    "precheck_reach",
    "max_restarts",
    "max_iterations",
    "abandon_error",
    "stage_iterations",
    "max_stages",
    "penalty_initial",
    "penalty_growth",
    "sharpness_initial",
    "sharpness_growth",
    "exponent_cap",
    "lambda_initial",
    "time_budget",
    "objective",
    "refine_iterations",
    "objective_starts",
)

_SpecFields = tuple[str, str, tuple[tuple[float, ...], tuple[float, ...]], tuple[float, ...], float]
_Reduced = tuple[Callable[..., Any], tuple[Any, ...]]


# FingerSpec ------------------------------------------------------------------------------


def _spec_fields(spec: FingerSpec) -> _SpecFields:
    """Return the constructor arguments of a finger spec (link frame, metres)."""
    start, end = spec.segment
    return (spec.name, spec.link, (tuple(start), tuple(end)), tuple(spec.pad), spec.radius)


def _reduce_finger_spec(spec: FingerSpec) -> _Reduced:
    return FingerSpec, _spec_fields(spec)


# Hand ------------------------------------------------------------------------------------


@functools.cache
def _builtin_signature(name: str) -> tuple[str, tuple[_SpecFields, ...]]:
    """Return the URDF text and finger specs of a built-in hand (cached per process)."""
    hand = Hand.builtin(name)
    return hand.urdf_text, tuple(_spec_fields(s) for s in hand.finger_specs)


def _builtin_name(text: str, specs: tuple[_SpecFields, ...]) -> str | None:
    """Return the built-in hand with this URDF text and these finger specs, if any."""
    for name in Hand.builtin_names():
        if _builtin_signature(name) == (text, specs):
            return name
    return None


def _rebuild_hand(
    builtin: str | None,
    text: str,
    specs: tuple[_SpecFields, ...],
    path: str | None,
) -> Hand:
    """Rebuild a pickled hand: built-in by name, else from its URDF path or its text.

    Parameters
    ----------
    builtin : str or None
        Name for :meth:`Hand.builtin`, or None.
    text : str
        The URDF text; empty for a built-in hand.
    specs : tuple
        The finger specs' constructor arguments, in spec order.
    path : str or None
        The URDF file the hand was read from, used when it still holds `text`.
    """
    if builtin is not None:
        return Hand.builtin(builtin)
    fingers = [FingerSpec(*fields) for fields in specs]
    if path is not None:
        try:
            same = Path(path).read_text(encoding="utf-8") == text
        except (OSError, UnicodeDecodeError):
            same = False
        if same:
            return Hand.from_urdf(path, fingers)
    return Hand.from_urdf_string(text, fingers)


def _reduce_hand(hand: Hand) -> _Reduced:
    text = hand.urdf_text
    specs = tuple(_spec_fields(s) for s in hand.finger_specs)
    builtin = _builtin_name(text, specs)
    if builtin is not None:
        return _rebuild_hand, (builtin, "", (), None)
    return _rebuild_hand, (None, text, specs, hand.urdf_path)


# SolveOptions ----------------------------------------------------------------------------


def _rebuild_options(fields: dict[str, Any]) -> SolveOptions:
    """Rebuild solver options from their fields (see :data:`SOLVE_OPTION_FIELDS`)."""
    return SolveOptions(**fields)


def _reduce_options(options: SolveOptions) -> _Reduced:
    return _rebuild_options, ({f: getattr(options, f) for f in SOLVE_OPTION_FIELDS},)


# Solution and ContactReport --------------------------------------------------------------


def _reduce_solution(sol: Solution) -> _Reduced:
    return Solution.from_dict, (sol.to_dict(),)


def _contact_fields(report: ContactReport) -> dict[str, Any]:
    """Return the fields of a contact report as in ``Solution.to_dict()["contacts"]``."""
    return {
        "finger": report.finger,
        "grasp": report.grasp,
        "position_error": report.position_error,
        "axis_dot": report.axis_dot,
        "pad_dot": report.pad_dot,
        "slide": report.slide,
        "position_ok": report.position_ok,
        "orientation_ok": report.orientation_ok,
        "pad_ok": report.pad_ok,
        "ok": report.ok,
    }


def _rebuild_contact(fields: dict[str, Any]) -> ContactReport:
    """Rebuild a contact report, carried by a placeholder one-contact solution."""
    error = float(fields["position_error"])
    identity = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    carrier = {
        "feasible": False,
        "wrist": identity,
        "wrist_quaternion": [0.0, 0.0, 0.0, 1.0],
        "joints": {},
        "dofs": [],
        "slides": {},
        "contacts": [fields],
        "errors": [error],
        "max_position_error": error,
        "reason": "",
        "termination": "restarts_exhausted",
        "iterations": 0,
        "restarts": 0,
        "penalty": 0.0,
        "fingers": [fields["finger"]],
        "limit_violations": [],
        "criteria": {
            "min_joint_margin": 0.0,
            "mean_joint_margin": 0.0,
            "max_normal_force": [math.inf],
        },
        "wrist_box_violation": 0.0,
        "approach_violation": 0.0,
    }
    return Solution.from_dict(carrier).contacts[0]


def _reduce_contact(report: ContactReport) -> _Reduced:
    return _rebuild_contact, (_contact_fields(report),)


# Registration ----------------------------------------------------------------------------


def register() -> None:
    """Register the reducers with :mod:`copyreg` (done on import; calling again is harmless)."""
    copyreg.pickle(FingerSpec, _reduce_finger_spec)
    copyreg.pickle(Hand, _reduce_hand)
    copyreg.pickle(SolveOptions, _reduce_options)
    copyreg.pickle(Solution, _reduce_solution)
    copyreg.pickle(ContactReport, _reduce_contact)


register()
