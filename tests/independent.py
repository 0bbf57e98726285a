"""Forward kinematics by an independent URDF implementation, for the re-checks.

The tests' re-checks (``conftest.check_solution`` and the collision and planning re-checks)
and the benchmark's judge (``benchmarks/common.verify``) compute link poses here, not with
``pinchgrasp.Hand.link_poses``: an error in the package's URDF reading or forward kinematics
(a joint axis sign, an origin's rpy, a mimic offset) would otherwise pass both the tests and
the judge. The implementation is yourdfpy (https://github.com/clemense/yourdfpy), a
maintained URDF parser whose forward kinematics (``URDF.update_cfg``, ``get_transform``) goes
through lxml and trimesh's transformations, sharing no code with the package.

Units: metres and radians. Frames: ``H`` the URDF root link (the hand frame of
``Hand.link_poses``), ``L`` a link; ``X_HL`` is the (4, 4) pose of ``L`` in ``H``.
"""

from __future__ import annotations

import io
from collections.abc import Mapping

import numpy as np
import yourdfpy
from numpy.typing import NDArray


class IndependentKinematics:
    """yourdfpy forward kinematics of one URDF (no meshes loaded).

    Parameters
    ----------
    urdf_text : str
        The URDF XML (for a ``pinchgrasp.Hand``, its ``urdf_text``).
    """

    def __init__(self, urdf_text: str) -> None:
        self._urdf = yourdfpy.URDF.load(
            io.BytesIO(urdf_text.encode()),
            build_scene_graph=True,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
        self.root: str = self._urdf.base_link
        """Name of the URDF root link (the frame ``H`` of every pose)."""
        self.dof_names: list[str] = list(self._urdf.actuated_joint_names)
        """The independent joints (movable, not ``<mimic>``), in file order."""
        self.link_names: list[str] = list(self._urdf.link_map)
        """Every link of the file."""
        self.mimics: dict[str, tuple[str, float, float]] = {
            name: (j.mimic.joint, float(j.mimic.multiplier), float(j.mimic.offset))
            for name, j in self._urdf.joint_map.items()
            if j.mimic is not None
        }
        """Mimic joint -> (source joint, multiplier, offset): ``q = multiplier q_src + offset``."""
        self.fixed: list[tuple[str, str]] = [
            (j.parent, j.child) for j in self._urdf.joint_map.values() if j.type == "fixed"
        ]
        """(parent, child) link names of every fixed joint."""

    def rigid_with(self, link: str) -> set[str]:
        """``link`` and every link joined to it by fixed joints only (one rigid body)."""
        body, grown = {link}, True
        while grown:
            more = {c for p, c in self.fixed if p in body} | {p for p, c in self.fixed if c in body}
            grown = not more <= body
            body |= more
        return body

    @classmethod
    def of(cls, hand: object) -> IndependentKinematics:
        """Return the instance for a ``pinchgrasp.Hand`` (cached per URDF text)."""
        text: str = hand.urdf_text  # type: ignore[attr-defined]
        found = _CACHE.get(text)
        if found is None:
            found = _CACHE[text] = cls(text)
        return found

    def link_poses(self, dofs: Mapping[str, float]) -> dict[str, NDArray[np.float64]]:
        """Return every link's pose ``X_HL`` at the given independent joint values.

        Parameters
        ----------
        dofs : mapping of str to float
            Value (rad or m) of every name in ``dof_names``; other keys (mimic joints,
            for instance) are ignored: yourdfpy computes each mimic joint from its source.

        Returns
        -------
        dict of str to ndarray
            Link name -> (4, 4) float64 homogeneous matrix, for every link of the file.

        Raises
        ------
        KeyError
            When a name of ``dof_names`` is missing from ``dofs``.
        """
        self._urdf.update_cfg({name: float(dofs[name]) for name in self.dof_names})
        return {
            link: np.array(self._urdf.get_transform(link, self.root), dtype=np.float64)
            for link in self.link_names
        }


_CACHE: dict[str, IndependentKinematics] = {}
