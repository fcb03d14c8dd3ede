"""A meshcat animation page of the quick reproduction in headless Chromium, offline.

The page must load without ``console.error``, uncaught exception or network
request, draw the robot into a WebGL canvas (pixels that are not the
background inside the robot's projected bounding box) and move it: two
screenshots taken while the animation plays differ inside that box. A copy
whose animation is never attached proves the motion check can fail.

The clip of a quick run lasts ~1 s and a software-rendered (SwiftShader)
screenshot takes a few hundred ms, so playback is slowed down (mixer
``timeScale``) to keep both screenshots inside the clip; the clip time at
each screenshot is read back and must lie strictly inside it.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ANIMATION = "fig3_nn_position"
#: Playback speed while screenshots are taken (1 = real time).
TIME_SCALE = 0.1
#: A pixel differs when the sum of its |ΔR| + |ΔG| + |ΔB| exceeds this.
PIXEL_THRESHOLD = 60
#: At least this many differing pixels count as "not blank" / "moved".
MIN_PIXELS = 200

# The robot's world bounding box projected to canvas pixels, the clip times and the WebGL state.
_STATE = """() => {
  const T = MeshCat.THREE, v = viewer;
  const gl = v.renderer.getContext();
  const obj = v.scene_tree.find(["meshcat", "ccrobot", "robot"]).object;
  obj.updateMatrixWorld(true);
  const box = new T.Box3().setFromObject(obj);
  const r = v.renderer.domElement.getBoundingClientRect();
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const x of [box.min.x, box.max.x]) for (const y of [box.min.y, box.max.y])
    for (const z of [box.min.z, box.max.z]) {
      const p = new T.Vector3(x, y, z).project(v.camera);
      const px = r.left + (p.x + 1) / 2 * r.width, py = r.top + (1 - p.y) / 2 * r.height;
      x0 = Math.min(x0, px); x1 = Math.max(x1, px); y0 = Math.min(y0, py); y1 = Math.max(y1, py);
    }
  const a = v.animator;
  return {
    webgl: !!gl && !gl.isContextLost(),
    box: box.isEmpty() ? null : [x0, y0, x1, y1],
    canvas: [r.left, r.top, r.width, r.height],
    times: a.actions.map(t => t.time),
    duration: a.duration,
    playing: a.playing,
  };
}"""
_RESTART = f"""() => {{
  const a = viewer.animator;
  a.mixer.timeScale = {TIME_SCALE};
  a.reset();
  a.play();
}}"""


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int32)


def _crop(img: np.ndarray, box: list[float]) -> np.ndarray:
    h, w = img.shape[:2]
    x0, y0 = max(int(np.floor(box[0])), 0), max(int(np.floor(box[1])), 0)
    x1, y1 = min(int(np.ceil(box[2])) + 1, w), min(int(np.ceil(box[3])) + 1, h)
    return img[y0:y1, x0:x1]


def _union(a: list[float], b: list[float]) -> list[float]:
    return [min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3])]


def animation_problems(visit: Any) -> list[str]:
    """Everything wrong with an opened animation page (empty when it is fine)."""
    page = visit.page
    problems = visit.problems()
    if page.evaluate("() => typeof viewer === 'undefined' || typeof MeshCat === 'undefined'"):
        return [*problems, "no meshcat viewer on the page"]
    state = page.evaluate(_STATE)
    if not state["webgl"]:
        problems.append("the viewer has no WebGL context")
    if state["box"] is None:
        return [*problems, "no robot in the scene"]
    page.evaluate(_RESTART)
    page.wait_for_timeout(100)
    s1, shot1 = page.evaluate(_STATE), _pixels(page.screenshot())
    page.wait_for_timeout(600)
    s2, shot2 = page.evaluate(_STATE), _pixels(page.screenshot())
    box = _union(s1["box"], s2["box"])

    # not blank: inside the robot's box, pixels that differ from their row's background
    # (the background is a vertical gradient; the canvas's left column is background)
    crop = _crop(shot1, box)
    left = shot1[int(max(box[1], 0)) : int(max(box[1], 0)) + crop.shape[0], :1]
    drawn = int(np.count_nonzero(np.abs(crop - left).sum(axis=2) > PIXEL_THRESHOLD))
    if drawn < MIN_PIXELS:
        problems.append(f"blank canvas: {drawn} robot pixels in its bounding box")

    t1, t2 = (s["times"][0] if s["times"] else -1.0 for s in (s1, s2))
    playing = s1["playing"] and s2["playing"] and 0 <= t1 < t2 < s2["duration"]
    if not playing:
        problems.append(
            f"not playing at the screenshots (clip times {t1:.3g}, {t2:.3g} of {s2['duration']:.3g} s)"
        )
    moved = np.abs(_crop(shot1, box) - _crop(shot2, box)).sum(axis=2) > PIXEL_THRESHOLD
    if int(np.count_nonzero(moved)) < MIN_PIXELS:
        problems.append(
            f"the robot did not move: {int(np.count_nonzero(moved))} pixels changed in its bounding box"
        )
    return problems


@pytest.fixture(scope="module")
def animation(reproduction: Path) -> Path:
    path = reproduction / "animations" / f"{ANIMATION}.html"
    assert path.is_file(), f"the reproduction wrote no {path.name}"
    return path


def test_webgl_context_exists(browser):
    page = browser.new_page()
    try:
        ok = page.evaluate(
            "() => { const c = document.createElement('canvas');"
            " const gl = c.getContext('webgl2') || c.getContext('webgl'); return !!gl; }"
        )
    finally:
        page.close()
    assert ok, "headless Chromium has no WebGL (needs --enable-unsafe-swiftshader)"


def test_animation_plays_offline(open_page, animation):
    with open_page(animation) as visit:
        assert animation_problems(visit) == []


def test_mutation_animation_never_attached_fails(open_page, animation, tmp_path):
    page = animation.read_text(encoding="utf-8")
    anchor = 'var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));'
    assert anchor in page
    copy = tmp_path / "frozen.html"
    copy.write_text(page.replace(anchor, anchor + "\nviewer.set_animation = function () {};"))
    with open_page(copy) as visit:
        problems = animation_problems(visit)
    assert any(p.startswith("not playing") for p in problems), problems
    assert any(p.startswith("the robot did not move") for p in problems), problems
    assert not any(p.startswith(("blank canvas", "console.error")) for p in problems), problems
