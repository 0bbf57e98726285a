"""A PNG of a scene with matplotlib (Agg, 3-D axes, equal aspect)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._extras import require
from pinchgrasp.render.decimate import cluster_decimate
from pinchgrasp.render.hand_geometry import hand_meshes
from pinchgrasp.render.scene import (
    FINGER_COLOURS,
    HAND_COLOUR,
    OBJECT_COLOUR,
    PAD_COLOUR,
    Scene,
)

#: Object triangles drawn at most (larger scans are decimated by vertex clustering).
MAX_OBJECT_FACES = 3000

#: Opacity of the object and of the hand's surfaces.
OBJECT_ALPHA, HAND_ALPHA = 0.75, 0.55

#: Normal arrows' length as a share of the scene's size.
ARROW_SHARE = 0.12

#: Direction the light comes from (view-independent shading), world frame.
LIGHT = np.array([0.4, -0.5, 0.75]) / np.linalg.norm([0.4, -0.5, 0.75])


def _rgba(rgb: Any, alpha: float) -> Any:
    """Append an alpha column to (k, 3) colours."""
    return np.column_stack([rgb, np.full(len(rgb), alpha)])


def _shade(vertices: NDArray[np.float64], faces: NDArray[np.int64], colour: str) -> Any:
    """Face colours lit by :data:`LIGHT` (two-sided Lambert plus ambient)."""
    from matplotlib.colors import to_rgb

    tri = vertices[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    light = 0.45 + 0.55 * np.abs(n @ LIGHT)
    return np.clip(np.asarray(to_rgb(colour))[None, :] * light[:, None], 0.0, 1.0)


def view_angles(scene: Scene) -> tuple[float, float]:
    """Elevation and azimuth (degrees) that look across the contacts.

    The camera looks horizontally across the line from the first contact to the
    mean of the others (so both sides of a pinch show), from the side away from
    the wrist (the hand behind the object, not in front of it).
    """
    p = scene.points
    if len(p) < 2:
        return 25.0, -60.0
    line = p[1:].mean(axis=0) - p[0]
    side = np.array([-line[1], line[0]])
    away = p.mean(axis=0)[:2] - scene.wrist[:2, 3]
    if side @ away < 0.0:
        side = -side
    return 25.0, float(np.degrees(np.arctan2(side[1], side[0])))


def render_png(
    scene: Scene, path: str | os.PathLike[str], *, size: tuple[float, float] = (8.0, 7.0)
) -> Path:
    """Draw the scene into a PNG file.

    Parameters
    ----------
    scene : Scene
        Hand configuration, object and contacts (world frame, metres).
    path : str or os.PathLike
        The PNG to write.
    size : (float, float)
        Figure size in inches (at 120 dpi).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    matplotlib = require("matplotlib", "render", "--render (pictures)")
    require("trimesh", "render", "--render (pictures)")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = plt.figure(figsize=size, dpi=120)
    # Contacts and arrows are drawn over the surfaces (always visible); the
    # surfaces are one collection so that matplotlib depth-sorts every triangle.
    ax: Any = fig.add_subplot(projection="3d", computed_zorder=False)
    verts, faces = cluster_decimate(
        scene.object_vertices(), np.asarray(scene.mesh.faces, dtype=np.int64), MAX_OBJECT_FACES
    )
    triangles = [verts[faces]]
    colours = [_rgba(_shade(verts, faces, OBJECT_COLOUR), OBJECT_ALPHA)]
    everything = [verts]
    for link in hand_meshes(scene.hand, scene.joints, scene.wrist):
        colour = PAD_COLOUR if link.pad else HAND_COLOUR
        triangles.append(link.vertices[link.faces])
        colours.append(_rgba(_shade(link.vertices, link.faces, colour), HAND_ALPHA))
        everything.append(link.vertices)
    surfaces = Poly3DCollection(np.concatenate(triangles), linewidths=0.0, zorder=1)
    surfaces.set_facecolor(np.concatenate(colours))
    ax.add_collection3d(surfaces)
    allv = np.concatenate(everything)
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float((hi - lo).max())
    arrow = ARROW_SHARE * 2.0 * half
    handles: list[Any] = [
        Patch(facecolor=OBJECT_COLOUR, alpha=0.5, label=f"object: {scene.object_name}"),
        Patch(facecolor=HAND_COLOUR, label="hand links"),
        Patch(facecolor=PAD_COLOUR, label="finger pads (distal segments)"),
    ]
    for k, (p, n, finger) in enumerate(zip(scene.points, scene.normals, scene.fingers)):
        colour = FINGER_COLOURS[k % len(FINGER_COLOURS)]
        ax.quiver(*p, *(arrow * n), color=colour, linewidth=2.5, arrow_length_ratio=0.3, zorder=10)
        ax.scatter(*p, color=colour, s=70, depthshade=False, edgecolors="black", zorder=11)
        handles.append(
            Line2D(
                [],
                [],
                marker="o",
                color=colour,
                markeredgecolor="black",
                linestyle="-",
                label=f"{finger} contact + normal",
            )
        )
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    elev, azim = view_angles(scene)
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.tick_params(labelsize=7)
    fig.suptitle(scene.title, fontsize=12, y=0.97)
    ax.set_title(scene.subtitle, fontsize=9)
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.85)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out)
    plt.close(fig)
    return out
