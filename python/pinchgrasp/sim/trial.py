"""One grasp in MuJoCo: place, squeeze, disturb in six directions, measure.

The schedule, per grasp, from a fresh ``mj_resetData`` (so a result depends on
its grasp alone, never on the grasp simulated before it in the same worker):

1. the wrist's mocap body at ``X_WH``, every hand joint at its solved value,
   the object at ``X_WO``, at rest; a penetration deeper than
   ``Criteria.max_penetration`` fails at once;
2. the servo targets ramp linearly from the solved to the squeeze configuration
   over ``close_time`` and stay there as long again;
3. the state after the squeeze is kept; for each direction of
   :data:`~pinchgrasp.sim.result.DIRECTIONS` in turn it is restored and a force
   of ``force_acceleration * mass`` pushes the object's centre of mass for
   ``disturb_time``, checked every 0.1 s; the first direction in which the object
   moves or turns beyond the criteria fails the grasp and ends its test.

Restoring the squeezed state rather than squeezing again for every direction
(as DexGraspBench does) gives the same state at a sixth of the cost: the
squeeze does not depend on the direction to come.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinchgrasp.sim._deps import SimModelError, require_mujoco
from pinchgrasp.sim._frames import quat_from_matrix
from pinchgrasp.sim.result import DIRECTIONS, GraspResult
from pinchgrasp.sim.scene import OBJECT_BODY, Scene
from pinchgrasp.sim.settings import Criteria, SimSettings

__all__ = ["Simulator", "Trial", "compile_scene"]

#: How often the object's pose is checked while a force acts, seconds.
CHECK_PERIOD = 0.1

_UNIT = {
    "+x": (1.0, 0.0, 0.0),
    "-x": (-1.0, 0.0, 0.0),
    "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
    "+z": (0.0, 0.0, 1.0),
    "-z": (0.0, 0.0, -1.0),
}


@dataclass(frozen=True)
class Trial:
    """The inputs of one grasp test (world frame, metres, radians).

    Attributes
    ----------
    wrist : ndarray, shape (4, 4)
        ``X_WH``.
    joints : dict of str to float
        Every movable joint's solved value (rad or m).
    start : ndarray, shape (n_dofs,)
        Servo targets at the solved configuration, ``Hand.dof_names`` order.
    squeeze : ndarray, shape (n_dofs,)
        Servo targets of the squeeze.
    object_pose : ndarray, shape (4, 4)
        ``X_WO``.
    squeeze_depths : tuple of float
        The core's depth per contact (m), passed through to the result.
    """

    wrist: NDArray[np.float64]
    joints: dict[str, float]
    start: NDArray[np.float64]
    squeeze: NDArray[np.float64]
    object_pose: NDArray[np.float64]
    squeeze_depths: tuple[float, ...] = ()


def compile_scene(scene: Scene) -> Any:
    """Return the compiled ``mujoco.MjModel`` of `scene`.

    Raises
    ------
    SimModelError
        When MuJoCo rejects the model (its message names the element).
    """
    mj = require_mujoco()
    try:
        return mj.MjModel.from_xml_string(scene.xml)
    except ValueError as exc:
        raise SimModelError(f"MuJoCo rejected the simulation model: {exc}") from None


class Simulator:
    """A compiled scene and its data: runs :class:`Trial` after :class:`Trial`.

    Parameters
    ----------
    scene : Scene
        The MJCF scene.
    settings : SimSettings
        The schedule and disturbance.
    criteria : Criteria
        When a grasp counts as held.
    """

    def __init__(self, scene: Scene, settings: SimSettings, criteria: Criteria) -> None:
        mj = require_mujoco()
        self._mj = mj
        self.scene, self.settings, self.criteria = scene, settings, criteria
        self.model = compile_scene(scene)
        self.data = mj.MjData(self.model)
        m = self.model
        self._mocap = int(m.body(scene.hand_root).mocapid[0])
        self._body = int(m.body(OBJECT_BODY).id)
        self._obj_q = int(m.joint("pg_object_joint").qposadr[0])
        self._q = {name: int(m.joint(name).qposadr[0]) for name in scene.joints}
        self._link = {int(m.geom(g).id): link for g, link in scene.link_of_geom.items()}
        self._mass = float(m.body_subtreemass[self._body])
        self._state_spec = mj.mjtState.mjSTATE_INTEGRATION
        self._state = np.empty(mj.mj_stateSize(m, self._state_spec))
        self._force = np.zeros(6)

    def run(self, trial: Trial) -> GraspResult:
        """Simulate one grasp; see the module docstring for the schedule."""
        mj, m, d = self._mj, self.model, self.data
        self._place(trial)
        penetration = self._penetration()
        if penetration > self.criteria.max_penetration:
            return GraspResult(
                held=False,
                displacement=0.0,
                rotation=0.0,
                failed="penetration",
                penetration=penetration,
                squeeze_depths=trial.squeeze_depths,
            )
        com0, quat0 = d.xipos[self._body].copy(), d.xquat[self._body].copy()
        self._close(trial)
        forces = self._contact_forces()
        mj.mj_getState(m, d, self._state, self._state_spec)
        displacements = [float("nan")] * len(DIRECTIONS)
        rotations = [float("nan")] * len(DIRECTIONS)
        failed = None
        for k, name in enumerate(DIRECTIONS):
            mj.mj_setState(m, d, self._state, self._state_spec)
            ok, displacements[k], rotations[k] = self._disturb(name, com0, quat0)
            if not ok:
                failed = name
                break
        tried = [v for v in displacements if v == v]
        turned = [v for v in rotations if v == v]
        return GraspResult(
            held=failed is None,
            displacement=max(tried),
            rotation=max(turned),
            failed=failed,
            penetration=penetration,
            contact_forces=forces,
            displacements=tuple(displacements),
            rotations=tuple(rotations),
            squeeze_depths=trial.squeeze_depths,
        )

    def _place(self, trial: Trial) -> None:
        """Reset, then put the wrist, joints, object and servo targets at the solved grasp."""
        mj, m, d = self._mj, self.model, self.data
        mj.mj_resetData(m, d)
        d.mocap_pos[self._mocap] = trial.wrist[:3, 3]
        d.mocap_quat[self._mocap] = quat_from_matrix(trial.wrist[:3, :3])
        for name, adr in self._q.items():
            d.qpos[adr] = trial.joints[name]
        a = self._obj_q
        d.qpos[a : a + 3] = trial.object_pose[:3, 3]
        d.qpos[a + 3 : a + 7] = quat_from_matrix(trial.object_pose[:3, :3])
        d.ctrl[:] = trial.start
        mj.mj_forward(m, d)

    def _penetration(self) -> float:
        """Deepest hand-object penetration of the current contacts, metres (0 without any)."""
        d = self.data
        return max((-float(c.dist) for c in d.contact[: d.ncon]), default=0.0)

    def _close(self, trial: Trial) -> None:
        """Ramp the servo targets to the squeeze, then hold them as long again."""
        mj, m, d = self._mj, self.model, self.data
        n = max(1, round(self.settings.close_time / self.settings.timestep))
        for i in range(2 * n):
            t = min(1.0, (i + 1) / n)
            d.ctrl[:] = (1.0 - t) * trial.start + t * trial.squeeze
            mj.mj_step(m, d)

    def _contact_forces(self) -> dict[str, float]:
        """Hand link -> summed normal force of its contacts with the object (N)."""
        mj, m, d = self._mj, self.model, self.data
        out: dict[str, float] = {}
        wrench = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            link = self._link.get(int(c.geom1)) or self._link.get(int(c.geom2))
            if link is None:
                continue
            mj.mj_contactForce(m, d, i, wrench)
            out[link] = out.get(link, 0.0) + float(wrench[0])
        return {k: out[k] for k in sorted(out)}

    def _disturb(self, name: str, com0: Any, quat0: Any) -> tuple[bool, float, float]:
        """Push the object along `name` for ``disturb_time``; (ok, displacement m, rotation rad)."""
        mj, m, d = self._mj, self.model, self.data
        s, c = self.settings, self.criteria
        d.xfrc_applied[self._body, :3] = np.multiply(_UNIT[name], s.force_acceleration * self._mass)
        per_check = max(1, round(CHECK_PERIOD / s.timestep))
        checks = max(1, round(s.disturb_time / (per_check * s.timestep)))
        moved = turned = 0.0
        for _ in range(checks):
            mj.mj_step(m, d, nstep=per_check)
            moved, turned = self._offset(com0, quat0)
            if moved >= c.max_displacement or turned >= c.max_rotation:
                d.xfrc_applied[self._body] = 0.0
                return False, moved, turned
        d.xfrc_applied[self._body] = 0.0
        return True, moved, turned

    def _offset(self, com0: Any, quat0: Any) -> tuple[float, float]:
        """Distance (m) of the centre of mass and angle (rad) of the object from where it began."""
        d = self.data
        moved = float(np.linalg.norm(d.xipos[self._body] - com0))
        dot = abs(float(np.dot(d.xquat[self._body], quat0)))
        return moved, 2.0 * float(np.arccos(min(1.0, dot)))
