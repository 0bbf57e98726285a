"""Pictures: the PNG render and the offline HTML viewer (also opened in headless Chromium)."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg
from pinchgrasp.examples import example_mesh
from pinchgrasp.planning import plan
from pinchgrasp.render import render_html, render_png, scene_from_plan
from pinchgrasp.render.hand_geometry import hand_meshes

matplotlib_image = pytest.importorskip("matplotlib.image")

#: Pixel standard deviation (0-1 scale) below which an image counts as blank.
BLANK_STD = 0.02


@pytest.fixture(scope="module")
def scene() -> object:
    result = plan(
        example_mesh("phone"), pg.Hand.dlr_hand2(), ["thumb", "index"], candidates=6, seed=0
    )
    assert result.grasps, "no grasp planned on the phone"
    return scene_from_plan(result)


def _pixels(path: Path) -> np.ndarray:
    image = matplotlib_image.imread(str(path))
    return np.asarray(image[..., :3], dtype=float)


def test_png_is_written_and_not_blank(scene: object, tmp_path: Path) -> None:
    out = render_png(scene, tmp_path / "scene.png")  # type: ignore[arg-type]
    pixels = _pixels(out)
    assert pixels.shape[0] >= 600 and pixels.shape[1] >= 600
    assert pixels.std() > BLANK_STD
    # The contact colours (orange thumb, blue index) appear in the picture.
    orange = np.abs(pixels - np.array([0xD5, 0x5E, 0x00]) / 255).max(axis=2) < 0.08
    blue = np.abs(pixels - np.array([0x00, 0x72, 0xB2]) / 255).max(axis=2) < 0.08
    assert orange.sum() > 20 and blue.sum() > 20


def test_hand_geometry_follows_the_wrist(scene: object) -> None:
    s = scene
    moved = np.eye(4)
    moved[:3, 3] = [0.1, -0.2, 0.3]
    a = hand_meshes(s.hand, s.joints, s.wrist)  # type: ignore[attr-defined]
    b = hand_meshes(s.hand, s.joints, moved @ s.wrist)  # type: ignore[attr-defined]
    assert len(a) == len(b) > 0
    for x, y in zip(a, b):
        np.testing.assert_allclose(y.vertices, x.vertices + moved[:3, 3], atol=1e-12)
    assert any(m.pad for m in a)


def test_html_is_offline(scene: object, tmp_path: Path) -> None:
    out = render_html(scene, tmp_path / "scene.html")  # type: ignore[arg-type]
    html = out.read_text()
    assert "<script src=" not in html.replace("'", '"')
    assert "Plotly.newPlot" in html and "mesh3d" in html


def test_html_shows_the_scene_in_headless_chromium(scene: object, tmp_path: Path) -> None:
    binary = shutil.which("chromium") or shutil.which("chromium-browser")
    if binary is None:
        if os.environ.get("PINCHGRASP_REQUIRE_CHROMIUM") == "1":
            pytest.fail("PINCHGRASP_REQUIRE_CHROMIUM=1 but no chromium binary on PATH")
        pytest.skip("chromium not installed (Debian package `chromium`); the screenshot check")
    page = render_html(scene, tmp_path / "scene.html")  # type: ignore[arg-type]
    shot = tmp_path / "shot.png"
    done = subprocess.run(
        [
            binary,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--virtual-time-budget=8000",
            f"--screenshot={shot}",
            "--window-size=1000,800",
            f"file://{page}",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert shot.is_file(), done.stderr[-2000:]
    pixels = _pixels(shot)
    assert pixels.shape[:2] == (800, 1000)
    assert pixels.std() > BLANK_STD, "the screenshot is blank"
    # WebGL drew the object: its blue-grey appears (not only the title and legend).
    grey_blue = np.abs(pixels - np.array([0x6F, 0x8F, 0xB0]) / 255).max(axis=2) < 0.25
    assert grey_blue.sum() > 500, "no object pixels in the screenshot"
