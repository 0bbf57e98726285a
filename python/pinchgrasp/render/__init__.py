"""Pictures of grasps: a PNG with matplotlib and an offline HTML viewer with plotly."""

from pinchgrasp.render.html import render_html
from pinchgrasp.render.png import render_png
from pinchgrasp.render.scene import Scene, make_scene, scene_from_plan

__all__ = ["Scene", "make_scene", "render_html", "render_png", "scene_from_plan"]
