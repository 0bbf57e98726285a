"""An offline HTML viewer of a scene with plotly (the plotly.js bundle is embedded)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._extras import require
from pinchgrasp.render.decimate import cluster_decimate
from pinchgrasp.render.hand_geometry import hand_meshes
from pinchgrasp.render.png import ARROW_SHARE
from pinchgrasp.render.scene import (
    FINGER_COLOURS,
    HAND_COLOUR,
    OBJECT_COLOUR,
    PAD_COLOUR,
    Scene,
)

#: Object triangles sent to the browser at most.
MAX_OBJECT_FACES = 20000


def _mesh_trace(
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    *,
    colour: str,
    opacity: float,
    name: str,
    legend: bool,
) -> Any:
    import plotly.graph_objects as go

    return go.Mesh3d(
        x=vertices[:, 0],
        y=vertices[:, 1],
        z=vertices[:, 2],
        i=faces[:, 0],
        j=faces[:, 1],
        k=faces[:, 2],
        color=colour,
        opacity=opacity,
        flatshading=True,
        name=name,
        legendgroup=name,
        showlegend=legend,
        hoverinfo="name",
    )


def _merged(parts: list[tuple[NDArray[np.float64], NDArray[np.int64]]]) -> tuple[Any, Any]:
    """One vertex and face array from several meshes."""
    offset, verts, faces = 0, [], []
    for v, f in parts:
        verts.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.concatenate(verts), np.concatenate(faces)


def render_html(scene: Scene, path: str | os.PathLike[str]) -> Path:
    """Write an interactive 3-D view of the scene that opens offline.

    Parameters
    ----------
    scene : Scene
        Hand configuration, object and contacts (world frame, metres).
    path : str or os.PathLike
        The HTML file to write; it embeds plotly.js (no CDN, about 4.5 MB).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    require("plotly", "render", "--html (pictures)")
    require("trimesh", "render", "--html (pictures)")
    import plotly.graph_objects as go

    verts, faces = cluster_decimate(
        scene.object_vertices(), np.asarray(scene.mesh.faces, dtype=np.int64), MAX_OBJECT_FACES
    )
    traces = [
        _mesh_trace(
            verts,
            faces,
            colour=OBJECT_COLOUR,
            opacity=0.45,
            name=f"object: {scene.object_name}",
            legend=True,
        )
    ]
    links = hand_meshes(scene.hand, scene.joints, scene.wrist)
    for pad, colour, label in ((False, HAND_COLOUR, "hand links"), (True, PAD_COLOUR, "pads")):
        parts = [(m.vertices, m.faces) for m in links if m.pad is pad]
        if parts:
            v, f = _merged(parts)
            traces.append(_mesh_trace(v, f, colour=colour, opacity=1.0, name=label, legend=True))
    size = float(np.ptp(np.concatenate([verts, *(m.vertices for m in links)]), axis=0).max())
    arrow = ARROW_SHARE * size
    for k, (p, n, finger) in enumerate(zip(scene.points, scene.normals, scene.fingers)):
        colour = FINGER_COLOURS[k % len(FINGER_COLOURS)]
        tip = p + arrow * n
        traces.append(
            go.Scatter3d(
                x=[p[0], tip[0]],
                y=[p[1], tip[1]],
                z=[p[2], tip[2]],
                mode="lines+markers",
                marker={"size": [6, 0.1], "color": colour},
                line={"color": colour, "width": 6},
                name=f"{finger} contact + normal",
            )
        )
        traces.append(
            go.Cone(
                x=[tip[0]],
                y=[tip[1]],
                z=[tip[2]],
                u=[n[0]],
                v=[n[1]],
                w=[n[2]],
                sizemode="absolute",
                sizeref=0.3 * arrow,
                anchor="tip",
                colorscale=[[0, colour], [1, colour]],
                showscale=False,
                showlegend=False,
                hoverinfo="skip",
            )
        )
    fig = go.Figure(data=traces)
    fig.update_layout(
        title={"text": f"{scene.title}<br><sub>{scene.subtitle}</sub>"},
        scene={
            "aspectmode": "data",
            "xaxis_title": "x (m)",
            "yaxis_title": "y (m)",
            "zaxis_title": "z (m)",
        },
        legend={"x": 0.01, "y": 0.95},
        margin={"l": 0, "r": 0, "t": 60, "b": 0},
    )
    out = Path(path)
    fig.write_html(out, include_plotlyjs=True, full_html=True)
    return out
