"""MJCF (MuJoCo) hand models, read with MuJoCo's own compiler and turned into URDF.

``mujoco.MjModel.from_xml_path`` resolves defaults, includes, frames, angle units and mesh
scaling; this module writes the compiled model as the URDF the core reads:

* one link per body, named as the body, whose frame is the body frame; the root is the
  one body under the world body (else a ``world`` link);
* hinge joints as revolute (continuous when unlimited) and slide joints as prismatic, axes
  and ranges as compiled; several joints of one body, or a joint placed off the body origin,
  become a chain through links ``<body>__<joint>`` ending in a fixed joint onto the body;
* bodies without joints as fixed joints; a free joint on the root body is dropped (the
  solve places the hand itself);
* collision geoms (``contype`` or ``conaffinity`` non-zero): boxes, spheres and cylinders
  as such, a capsule as a cylinder and two spheres, meshes and ellipsoids as OBJ files of
  the compiled vertices in a cache folder (the collision model takes their convex hulls);
* joint equality constraints ``q1 = c0 + c1 q2`` as ``<mimic>``.

What cannot be expressed so is never dropped silently: a fixed tendon (the Shadow hand's
``J0 = J1 + J2``) only drives its joints through an actuator and leaves them independent in
the kinematics, so they stay independent DOF and a :class:`MjcfCouplingWarning` says so; a
tendon equality constraint likewise (warned, not enforced); a nonlinear joint polynomial, a
joint fixed by an equality, or a ball joint raise :class:`MjcfError`.

Frames: the hand frame ``H`` is the root body's frame. Lengths in metres, angles in
radians.
"""

from __future__ import annotations

import hashlib
import math
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import FingerSpec, Hand, PinchGraspError
from pinchgrasp._extras import require

if TYPE_CHECKING:
    from os import PathLike

__all__ = ["MjcfCouplingWarning", "MjcfError", "PinchGraspWarning", "load", "urdf_from_mjcf"]

#: MuJoCo's enum values (mjtJoint, mjtGeom, mjtEq), fixed by its C API.
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3
_PLANE, _SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _MESH = 0, 2, 3, 4, 5, 6, 7
_EQ_JOINT, _EQ_TENDON = 2, 3

#: Polynomial coefficients below this are taken as zero (a linear coupling).
_LINEAR = 1e-12

#: Rings and segments of the tessellated ellipsoid.
_ELLIPSOID_SEGMENTS = 16


class PinchGraspWarning(UserWarning):
    """Base class of pinchgrasp's warnings."""


class MjcfCouplingWarning(PinchGraspWarning):
    """An MJCF coupling (tendon, inactive equality) that the hand model does not enforce."""


class MjcfError(PinchGraspError):
    """The MJCF cannot be read (mujoco missing) or holds what the hand model cannot express."""


@dataclass
class _Urdf:
    """URDF text being written, with the mesh files it needs and the notes on what was done."""

    lines: list[str] = field(default_factory=list)
    meshes: dict[str, str] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def _mujoco() -> Any:
    return require("mujoco", "mjcf", "reading MJCF")


def _num(v: float) -> str:
    return repr(float(v))


def _vec(v: Sequence[float] | NDArray[np.float64]) -> str:
    return " ".join(_num(x) for x in v)


def _rpy(rot: NDArray[np.float64]) -> tuple[float, float, float]:
    """URDF roll, pitch, yaw of a rotation matrix ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    pitch = math.atan2(-rot[2, 0], math.hypot(rot[0, 0], rot[1, 0]))
    if math.hypot(rot[0, 0], rot[1, 0]) < 1e-12:
        return math.atan2(-rot[1, 2], rot[1, 1]), pitch, 0.0
    return math.atan2(rot[2, 1], rot[2, 2]), pitch, math.atan2(rot[1, 0], rot[0, 0])


def _rotation(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation matrix of a MuJoCo quaternion ``(w, x, y, z)``."""
    w, x, y, z = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _origin(rot: NDArray[np.float64], pos: NDArray[np.float64]) -> str:
    return f'<origin xyz="{_vec(pos)}" rpy="{_vec(_rpy(rot))}"/>'


def _name(model: Any, kind: Any, index: int, fallback: str) -> str:
    name: str | None = _mujoco().mj_id2name(model, kind, index)
    return name if name else f"{fallback}{index}"


def _obj_text(vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> str:
    rows = [f"v {_vec(v)}" for v in vertices]
    rows += [f"f {f[0] + 1} {f[1] + 1} {f[2] + 1}" for f in faces]
    return "\n".join(rows) + "\n"


def _ellipsoid(radii: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return a UV ellipsoid's vertices (m, its frame) and triangles, shapes (V, 3), (F, 3)."""
    n = _ELLIPSOID_SEGMENTS
    polar = np.linspace(0.0, math.pi, n // 2 + 1)
    azimuth = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    p, a = np.meshgrid(polar, azimuth, indexing="ij")
    unit = np.stack([np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1)
    vertices = (unit * radii).reshape(-1, 3)
    faces = []
    for i in range(n // 2):
        for k in range(n):
            a0, b0 = i * n + k, i * n + (k + 1) % n
            faces += [[a0, a0 + n, b0 + n], [a0, b0 + n, b0]]
    return vertices, np.asarray(faces, dtype=np.int64)


def _geoms(model: Any, body: int, out: _Urdf) -> list[str]:
    """``<collision>`` elements of a body's collision geoms, body frame."""
    mj = _mujoco()
    rows = []
    for g in range(model.body_geomadr[body], model.body_geomadr[body] + model.body_geomnum[body]):
        if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0:
            continue
        kind, size = int(model.geom_type[g]), model.geom_size[g]
        rot, pos = _rotation(model.geom_quat[g]), model.geom_pos[g]
        name = _name(model, mj.mjtObj.mjOBJ_GEOM, g, "geom")
        shapes: list[tuple[NDArray[np.float64], str]] = []
        if kind == _BOX:
            shapes.append((pos, f'<box size="{_vec(2 * size)}"/>'))
        elif kind == _SPHERE:
            shapes.append((pos, f'<sphere radius="{_num(size[0])}"/>'))
        elif kind in (_CYLINDER, _CAPSULE):
            shapes.append(
                (pos, f'<cylinder radius="{_num(size[0])}" length="{_num(2 * size[1])}"/>')
            )
            if kind == _CAPSULE:
                for sign in (-1.0, 1.0):
                    end = pos + rot @ np.array([0.0, 0.0, sign * size[1]])
                    shapes.append((end, f'<sphere radius="{_num(size[0])}"/>'))
        elif kind in (_MESH, _ELLIPSOID):
            if kind == _MESH:
                m = model.geom_dataid[g]
                v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
                f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
                vertices, faces = model.mesh_vert[v0 : v0 + nv], model.mesh_face[f0 : f0 + nf]
            else:
                vertices, faces = _ellipsoid(size)
            text = _obj_text(np.asarray(vertices, float), np.asarray(faces, np.int64))
            file = f"{hashlib.sha256(text.encode()).hexdigest()[:20]}.obj"
            out.meshes[file] = text
            shapes.append((pos, f'<mesh filename="{file}"/>'))
        else:
            out.notes.append(f"geom '{name}' of type {kind} (plane, height field) is left out")
        for at, shape in shapes:
            rows.append(
                f"    <collision name={quoteattr(name)}>{_origin(rot, at)}"
                f"<geometry>{shape}</geometry></collision>"
            )
    return rows


def _joint_element(
    model: Any, j: int, name: str, parent: str, child: str, origin: str, mimic: str
) -> str:
    kind = int(model.jnt_type[j])
    limited = bool(model.jnt_limited[j])
    lower, upper = (float(x) - float(model.qpos0[model.jnt_qposadr[j]]) for x in model.jnt_range[j])
    if kind == _SLIDE and not limited:
        raise MjcfError(f"slide joint '{name}' has no range; the hand model needs one")
    urdf_kind = {_HINGE: "revolute" if limited else "continuous", _SLIDE: "prismatic"}[kind]
    limit = f'<limit lower="{_num(lower)}" upper="{_num(upper)}" effort="0" velocity="0"/>'
    return (
        f"  <joint name={quoteattr(name)} type={quoteattr(urdf_kind)}>"
        f"<parent link={quoteattr(parent)}/><child link={quoteattr(child)}/>{origin}"
        f'<axis xyz="{_vec(model.jnt_axis[j])}"/>{limit if limited else ""}{mimic}</joint>'
    )


def _fixed(name: str, parent: str, child: str, origin: str) -> str:
    return (
        f'  <joint name={quoteattr(name)} type="fixed"><parent link={quoteattr(parent)}/>'
        f"<child link={quoteattr(child)}/>{origin}</joint>"
    )


def _mimics(model: Any, joint_names: list[str], out: _Urdf) -> dict[int, str]:
    """``<mimic>`` elements per joint from the joint equality constraints; warns on tendons."""
    mimic: dict[int, str] = {}
    for e in range(model.neq):
        kind, a, b = int(model.eq_type[e]), int(model.eq_obj1id[e]), int(model.eq_obj2id[e])
        if kind == _EQ_TENDON:
            out.notes.append(
                f"tendon equality constraint {e} is not enforced: its joints stay independent"
            )
            continue
        if kind != _EQ_JOINT:
            out.notes.append(f"equality constraint {e} (type {kind}) is not a joint coupling")
            continue
        if not model.eq_active0[e]:
            out.notes.append(f"joint equality {e} is inactive at load and is not enforced")
            continue
        coef = np.asarray(model.eq_data[e][:5], dtype=float)
        if b < 0:
            raise MjcfError(
                f"joint equality {e} fixes joint '{joint_names[a]}' at {coef[0]}; "
                "a joint held by an equality is not supported (make it a body without joint)"
            )
        if np.any(np.abs(coef[2:]) > _LINEAR):
            raise MjcfError(
                f"joint equality {e} couples '{joint_names[a]}' to '{joint_names[b]}' by the "
                f"polynomial {coef.tolist()}; only linear couplings (mimic) are supported"
            )
        # MuJoCo: q1 - qpos0_1 = c0 + c1 (q2 - qpos0_2) + ...; the URDF values are q - qpos0.
        mimic[a] = (
            f"<mimic joint={quoteattr(joint_names[b])} multiplier={quoteattr(_num(coef[1]))} "
            f"offset={quoteattr(_num(coef[0]))}/>"
        )
    for t in range(model.ntendon):
        mj = _mujoco()
        name = _name(model, mj.mjtObj.mjOBJ_TENDON, t, "tendon")
        adr, num = model.tendon_adr[t], model.tendon_num[t]
        terms = [
            f"{model.wrap_prm[w]:g} * {joint_names[model.wrap_objid[w]]}"
            for w in range(adr, adr + num)
            if int(model.wrap_type[w]) == int(mj.mjtWrap.mjWRAP_JOINT)
        ]
        out.notes.append(
            f"tendon '{name}' ({' + '.join(terms) or 'spatial'}) couples its joints only "
            "through forces (actuators, limits), not in the kinematics: they are kept as "
            "independent DOF"
        )
    return mimic


def _body_rows(
    model: Any, b: int, names: list[str], joint_names: list[str], mimic: dict[int, str], out: _Urdf
) -> None:
    """Append the links and joints of body `b` (not the root), in its parent's frame."""
    parent = names[model.body_parentid[b]]
    rot, pos = _rotation(model.body_quat[b]), np.asarray(model.body_pos[b], float)
    joints = [
        j
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b])
        if model.body_jntadr[b] >= 0
    ]
    for j in joints:
        if int(model.jnt_type[j]) in (_FREE, _BALL):
            raise MjcfError(
                f"joint '{joint_names[j]}' of body '{names[b]}' is a free or ball joint; "
                "the hand model has hinge and slide joints only"
            )
    if not joints:
        out.lines.append(_fixed(f"{names[b]}__fixed", parent, names[b], _origin(rot, pos)))
        return
    # Joint frames: the body orientation at the joint's position; each joint turns the
    # frame the next one is placed in, as in MuJoCo's kinematics.
    link, previous = parent, np.zeros(3)
    for k, j in enumerate(joints):
        jpos = np.asarray(model.jnt_pos[j], float)
        origin = _origin(rot, pos + rot @ jpos) if k == 0 else _origin(np.eye(3), jpos - previous)
        last = k == len(joints) - 1
        child = names[b] if last and not jpos.any() else f"{names[b]}__{joint_names[j]}"
        if child != names[b]:
            out.lines.append(f"  <link name={quoteattr(child)}/>")
        out.lines.append(
            _joint_element(model, j, joint_names[j], link, child, origin, mimic.get(j, ""))
        )
        link, previous = child, jpos
    if link != names[b]:
        out.lines.append(
            _fixed(f"{names[b]}__fixed", link, names[b], _origin(np.eye(3), -previous))
        )


def _qpos0_note(model: Any, joint_names: list[str], out: _Urdf) -> None:
    for j in range(model.njnt):
        if int(model.jnt_type[j]) in (_HINGE, _SLIDE) and model.qpos0[model.jnt_qposadr[j]] != 0:
            out.notes.append(
                f"joint '{joint_names[j]}' has ref {model.qpos0[model.jnt_qposadr[j]]}: the hand's "
                "joint value is MuJoCo's qpos minus it"
            )


def _compile(path: Path) -> tuple[str, _Urdf]:
    """URDF text and mesh files of the compiled MJCF at `path`."""
    mj = _mujoco()
    try:
        model = mj.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise MjcfError(f"MuJoCo cannot compile {path}: {exc}") from exc
    out = _Urdf()
    names = [_name(model, mj.mjtObj.mjOBJ_BODY, b, "body") for b in range(model.nbody)]
    joint_names = [_name(model, mj.mjtObj.mjOBJ_JOINT, j, "joint") for j in range(model.njnt)]
    tops = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    root = tops[0] if len(tops) == 1 else 0
    if root and model.body_jntnum[root]:
        kinds = {
            int(model.jnt_type[j])
            for j in range(
                model.body_jntadr[root], model.body_jntadr[root] + model.body_jntnum[root]
            )
        }
        if kinds != {_FREE}:
            root = 0
        else:
            out.notes.append(f"the free joint of the root body '{names[root]}' is dropped")
    mimic = _mimics(model, joint_names, out)
    _qpos0_note(model, joint_names, out)
    links = [b for b in range(model.nbody) if b != 0 or root == 0]
    for b in links:
        out.lines.append(f"  <link name={quoteattr(names[b])}>")
        out.lines.extend(_geoms(model, b, out))
        out.lines.append("  </link>")
    for b in range(1, model.nbody):
        if b != root:
            _body_rows(model, b, names, joint_names, mimic, out)
    robot = model.names.split(b"\x00", 1)[0].decode() or path.stem
    header = (
        f'<?xml version="1.0"?>\n<!-- Written by pinchgrasp.mjcf from {path.name} as '
        "compiled by MuJoCo. -->\n"
        f"<robot name={quoteattr(robot)}>"
    )
    return "\n".join([header, *out.lines, "</robot>", ""]), out


def _cache_root() -> Path:
    env = os.environ.get("PINCHGRASP_CACHE")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "pinchgrasp"


def _write(path: Path, text: str) -> None:
    if path.is_file():
        return
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def urdf_from_mjcf(
    path: str | PathLike[str], cache_dir: str | PathLike[str] | None = None
) -> tuple[Path, list[str]]:
    """Write the URDF (and mesh files) of an MJCF hand; return its path and the notes.

    Parameters
    ----------
    path : str or os.PathLike
        The MJCF file.
    cache_dir : str or os.PathLike, optional
        Where to write; default ``$PINCHGRASP_CACHE``, else ``$XDG_CACHE_HOME/pinchgrasp``
        or ``~/.cache/pinchgrasp``, under ``mjcf/<content hash>/``. The files must stay
        while the hand is used: its collision model reads the meshes on first use.

    Returns
    -------
    urdf : pathlib.Path
        The URDF file; link frames are MuJoCo's body frames (m, rad).
    notes : list of str
        What was not carried over (tendons, inactive equalities, geoms left out).

    Raises
    ------
    MjcfError
        mujoco is not installed, the file does not compile, or it holds a ball joint, an
        unlimited slide joint, a nonlinear or fixing joint equality.
    """
    source = Path(path)
    if not source.is_file():
        raise MjcfError(f"MJCF file not found: {source}")
    text, out = _compile(source)
    digest = hashlib.sha256(text.encode()).hexdigest()[:20]
    folder = Path(cache_dir) if cache_dir is not None else _cache_root() / "mjcf" / digest
    folder.mkdir(parents=True, exist_ok=True)
    for name, mesh in out.meshes.items():
        _write(folder / name, mesh)
    urdf = folder / f"{source.stem}.urdf"
    if urdf.is_file() and urdf.read_text(encoding="utf-8") != text:
        urdf.unlink()
    _write(urdf, text)
    return urdf, out.notes


def load(
    path: str | PathLike[str],
    fingers: Sequence[FingerSpec] | None = None,
    tips: Sequence[str] | None = None,
) -> Hand:
    """Load an MJCF hand (see :meth:`pinchgrasp.Hand.from_mjcf`).

    Parameters
    ----------
    path : str or os.PathLike
        The MJCF file.
    fingers : sequence of FingerSpec, optional
        Finger specs on the body names (distal link frames = body frames); inferred when
        None.
    tips : sequence of str, optional
        Tip body names to infer the fingers from (not with `fingers`).

    Returns
    -------
    Hand
        The hand; its frame is the root body's frame.

    Raises
    ------
    MjcfError
        As :func:`urdf_from_mjcf`.

    Warns
    -----
    MjcfCouplingWarning
        For each coupling or geom not carried over (tendons, inactive equalities).
    """
    urdf, notes = urdf_from_mjcf(path)
    for note in notes:
        warnings.warn(f"{Path(path).name}: {note}", MjcfCouplingWarning, stacklevel=3)
    if fingers is not None:
        return Hand.from_urdf(urdf, list(fingers))
    return Hand.from_urdf(urdf, tips=None if tips is None else list(tips))
