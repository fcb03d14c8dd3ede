"""ccrobot.viz.scene / ccrobot.viz.animate and ``ccrobot animate``.

The offline page is decoded back into meshcat commands (base64 → msgpack)
and checked against the URDF (read here with ElementTree, independently of
yourdfpy) and against the run log; the live viewer's sockets are inspected.
"""

from __future__ import annotations

import asyncio
import base64
import json
import math
import re
import time
import urllib.request
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import umsgpack

import ccrobot
from ccrobot.cli import main as cli_main
from ccrobot.errors import CcrobotError, ConfigError, OutputError
from ccrobot.experiments import run
from ccrobot.experiments.config import load_scenario
from ccrobot.experiments.runner import load_run, run_scenario, write_run
from ccrobot.viz import animate as va
from ccrobot.viz import scene as vs

FPS = 30.0
# Anything a browser would fetch over the network: attributes, CSS url()/@import, fetch().
REMOTE = re.compile(
    r"""(?:\b(?:src|href)\s*=\s*["']?\s*(?:https?:)?//)|(?:url\(\s*["']?\s*(?:https?:)?//)"""
    r"""|(?:@import\s+["']?(?:https?:)?//)|(?:fetch\(\s*["'`](?:https?:)?//)""",
    re.IGNORECASE,
)


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """1 s runs: a mass-spring-damper force run and a wall-contact run."""
    base = tmp_path_factory.mktemp("viz_runs")
    out = {}
    for name in ("nn_force", "free_to_contact"):
        res = run(load_scenario(name, {"duration": 1.0}))  # default engine (compiled if possible)
        out[name] = write_run(res, base / name)
    return out


@pytest.fixture(scope="module")
def pages(runs, tmp_path_factory) -> dict[str, tuple[str, list[dict]]]:
    """The HTML of each run (written through the CLI) and its decoded commands."""
    base = tmp_path_factory.mktemp("viz_html")
    out = {}
    for name, d in runs.items():
        html = base / f"{name}.html"
        assert cli_main(["animate", str(d), "--html", str(html)]) == 0
        page = html.read_text(encoding="utf-8")
        out[name] = (page, decode(page))
    return out


def decode(page: str) -> list[dict]:
    block = page[page.index("var ccrobotCommands") :]
    block = block[: block.index("];")]
    return [
        umsgpack.unpackb(base64.b64decode(s)) for s in re.findall(r'"([A-Za-z0-9+/=]+)"', block)
    ]


def by_path(cmds: list[dict], kind: str) -> dict[str, dict]:
    return {c["path"]: c for c in cmds if c["type"] == kind}


def matrix(cmd: dict) -> np.ndarray:
    return np.array(cmd["matrix"], dtype=float).reshape(4, 4).T  # meshcat sends column-major


def urdf_visuals(path: Path) -> dict[str, list[tuple[str, tuple[float, ...]]]]:
    out: dict[str, list[tuple[str, tuple[float, ...]]]] = {}
    for link in ET.parse(path).getroot().findall("link"):
        for vis in link.findall("visual"):
            g = vis.find("geometry")
            box, cyl = g.find("box"), g.find("cylinder")
            if box is not None:
                out.setdefault(link.get("name"), []).append(
                    ("box", tuple(map(float, box.get("size").split())))
                )
            elif cyl is not None:
                out.setdefault(link.get("name"), []).append(
                    ("cylinder", (float(cyl.get("radius")), float(cyl.get("length"))))
                )
    return out


def frame_rows(t: np.ndarray, fps: float) -> np.ndarray:
    frames = np.arange(int(math.floor((t[-1] - t[0]) * fps + 1e-9)) + 1) / fps + t[0]
    return np.array([int(np.argmin(np.abs(t - f))) for f in frames])


def tracks(cmds: list[dict]) -> dict[str, dict[str, list]]:
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    return {
        a["path"]: {tr["name"]: [k["value"] for k in tr["keys"]] for tr in a["clip"]["tracks"]}
        for a in anim["animations"]
    }


# ----------------------------------------------------------------------------- offline HTML
def test_html_is_self_contained(pages):
    for page, _ in pages.values():
        assert REMOTE.search(page) is None
        assert va.remote_references(page) == []
        assert "<iframe" not in page.lower() and "<link" not in page.lower()
        assert "MeshCat.Viewer" in page  # the viewer itself is inlined, not fetched
        assert "fetch(" not in page[page.index("var ccrobotCommands") :]


def test_remote_reference_checker_flags_remote_resources():
    bad = [
        '<script src="https://cdn.example/x.js"></script>',
        "<link href='//cdn.example/s.css'>",
        "<style>a{background:url(http://x/y.png)}</style>",
        "<style>@import 'https://x/y.css';</style>",
        'fetch("https://x/y")',
    ]
    for b in bad:
        assert va.remote_references(b), b
    ok = 'document.createElementNS("http://www.w3.org/1999/xhtml","canvas"); url(data:image/png;base64,AA)'
    assert va.remote_references(ok) == []


def test_html_contains_every_urdf_visual(pages, runs):
    robot = ccrobot.load_robot(load_run(runs["nn_force"]).config["robot"])
    expected = urdf_visuals(Path(robot.description.path))
    assert expected, "the URDF has visuals"
    page, cmds = pages["nn_force"]
    objects = by_path(cmds, "set_object")
    for link, visuals in expected.items():
        assert link in page  # link names are in the page (commands and summary)
        for k, (kind, size) in enumerate(visuals):
            geom = objects[f"/meshcat/ccrobot/robot/{link}/visual_{k}"]["object"]["geometries"][0]
            if kind == "box":
                got = (geom["width"], geom["height"], geom["depth"])
                np.testing.assert_allclose(got, size, rtol=1e-6)
            else:
                np.testing.assert_allclose((geom["radiusTop"], geom["height"]), size, rtol=1e-6)
    summary = json.loads(
        re.search(
            r'<script type="application/json" id="ccrobot-scene">(.*?)</script>', page, re.S
        ).group(1)
    )
    assert summary["robot"] == robot.name
    assert set(expected) <= set(summary["links"])
    boxes = [v["size"] for v in summary["visuals"] if v["kind"] == "box"]
    assert [0.3, 0.02, 0.01] in [[round(s, 6) for s in b] for b in boxes]


def test_animation_follows_the_log(pages, runs):
    run = load_run(runs["nn_force"])
    robot = ccrobot.load_robot(run.config["robot"])
    _, cmds = pages["nn_force"]
    tr = tracks(cmds)
    rows = frame_rows(run.log["t"], FPS)
    assert len(rows) == 30  # frames at k/30 s for t = 0 … 0.999 s
    # the task point follows the logged task position (plant FK), float32 precision
    pos = np.array(tr["/meshcat/ccrobot/robot/task_point"][".position"])
    assert pos.shape == (len(rows), 3)
    np.testing.assert_allclose(pos[:, :2], run.log["x"][rows, :2], atol=1e-6)
    np.testing.assert_allclose(pos[:, 2], vs.OVERLAY_HEIGHT, atol=1e-7)
    # each moving link's track is its Pinocchio frame placement at the logged q
    import pinocchio as pin

    data = robot.model.createData()
    k = len(rows) // 2
    pin.framesForwardKinematics(robot.model, data, run.log["q"][rows[k]])
    for link in ("leg1_proximal", "leg3_distal", "platform"):
        M = data.oMf[robot.model.getFrameId(link, pin.FrameType.BODY)]
        np.testing.assert_allclose(
            tr[f"/meshcat/ccrobot/robot/{link}"][".position"][k], M.translation, atol=1e-6
        )
        qx, qy, qz, qw = tr[f"/meshcat/ccrobot/robot/{link}"][".quaternion"][k]
        quat = pin.Quaternion(M.rotation)
        assert abs(abs(qw * quat.w + qx * quat.x + qy * quat.y + qz * quat.z) - 1.0) < 1e-6
    # the base never moves: it is not animated
    assert "/meshcat/ccrobot/robot/base" not in tr


def test_force_arrow_length_and_direction(pages, runs):
    run = load_run(runs["nn_force"])
    _, cmds = pages["nn_force"]
    summary_scale = json.loads(
        re.search(r'id="ccrobot-scene">(.*?)</script>', pages["nn_force"][0], re.S).group(1)
    )["force_scale_m_per_N"]
    assert summary_scale == vs.auto_force_scale(run.log["F"][:, :2])
    tr = tracks(cmds)
    rows = frame_rows(run.log["t"], FPS)
    F = run.log["F"][rows, :2]
    mag = np.hypot(F[:, 0], F[:, 1])
    length = np.where(mag > vs.FORCE_THRESHOLD, summary_scale * mag, 0.0)
    head = np.array([v[0] for v in tr["/meshcat/ccrobot/force/head"][".scale"]])
    head_x = np.array([v[0] for v in tr["/meshcat/ccrobot/force/head"][".position"]])
    shaft = np.array([v[0] for v in tr["/meshcat/ccrobot/force/shaft"][".scale"]])
    drawn = np.where(length > 0, head_x + head * vs.ARROW_HEAD_LENGTH, 0.0)  # tip of the cone
    np.testing.assert_allclose(drawn, length, atol=1e-6)
    np.testing.assert_allclose(
        shaft, np.maximum(length - vs.ARROW_HEAD_LENGTH, 1e-6), rtol=1e-5, atol=1e-7
    )
    # arrow frame x axis along F (the force on the environment)
    k = int(np.argmax(mag))
    qx, qy, qz, qw = tr["/meshcat/ccrobot/force"][".quaternion"][k]
    angle = 2 * math.atan2(qz, qw)
    assert abs(qx) < 1e-6 and abs(qy) < 1e-6
    assert abs(math.remainder(angle - math.atan2(F[k, 1], F[k, 0]), 2 * math.pi)) < 1e-5


def test_mass_spring_damper_environment(pages, runs):
    run = load_run(runs["nn_force"])
    _, cmds = pages["nn_force"]
    rest = np.array(run.config["environment.rest_pose"])
    M = matrix(by_path(cmds, "set_transform")["/meshcat/ccrobot/environment/rest"])
    np.testing.assert_allclose(M[:2, 3], rest[:2], atol=1e-6)
    geom = by_path(cmds, "set_object")["/meshcat/ccrobot/environment/rest"]["object"]
    assert geom["materials"][0]["transparent"] and geom["materials"][0]["opacity"] < 1
    # spring: from the rest pose to the task point
    tr = tracks(cmds)
    rows = frame_rows(run.log["t"], FPS)
    d = run.log["x"][rows, :2] - rest[:2]
    np.testing.assert_allclose(
        tr["/meshcat/ccrobot/environment/spring"][".position"],
        np.c_[np.tile(rest[:2], (len(rows), 1)), np.full(len(rows), vs.OVERLAY_HEIGHT)],
        atol=1e-6,
    )
    np.testing.assert_allclose(
        [s[0] for s in tr["/meshcat/ccrobot/environment/spring"][".scale"]],
        np.hypot(d[:, 0], d[:, 1]),
        atol=1e-6,
    )


def test_wall_box_face_on_the_wall_surface(pages, runs):
    run = load_run(runs["free_to_contact"])
    _, cmds = pages["free_to_contact"]
    n = np.array(run.config["environment.wall_normal"], dtype=float)
    n /= np.linalg.norm(n)
    offset = float(run.config["environment.wall_offset"])
    geom = by_path(cmds, "set_object")["/meshcat/ccrobot/environment/wall"]["object"]["geometries"][
        0
    ]
    M = matrix(by_path(cmds, "set_transform")["/meshcat/ccrobot/environment/wall"])
    np.testing.assert_allclose(M[:2, 0], n, atol=1e-6)  # box x axis = wall normal
    face = M[:2, 3] + 0.5 * geom["width"] * n
    assert abs(n @ face - offset) < 1e-6
    assert n @ M[:2, 3] < offset  # the box is on the wall side, not in free space
    assert "/meshcat/ccrobot/environment/rest" not in by_path(cmds, "set_object")


def test_trajectories_are_polylines_in_the_plane(pages, runs):
    run = load_run(runs["nn_force"])
    _, cmds = pages["nn_force"]
    objects = by_path(cmds, "set_object")
    for name, key in (("desired", "xd"), ("commanded", "xc"), ("actual", "x")):
        obj = objects[f"/meshcat/ccrobot/trajectory/{name}"]["object"]
        assert obj["object"]["type"] == "Line"
        arr = obj["geometries"][0]["data"]["attributes"]["position"]["array"]
        pts = np.frombuffer(arr.data, dtype=np.float32).reshape(-1, 3)
        np.testing.assert_allclose(pts[0, :2], run.log[key][0, :2], atol=1e-6)
        np.testing.assert_allclose(pts[-1, :2], run.log[key][-1, :2], atol=1e-6)
        np.testing.assert_allclose(pts[:, 2], vs.OVERLAY_HEIGHT, atol=1e-7)


def test_root_centres_home_and_camera_is_set(pages, runs):
    robot = ccrobot.load_robot("planar_4rrr")
    _, cmds = pages["nn_force"]
    M = matrix(by_path(cmds, "set_transform")["/meshcat/ccrobot"])
    np.testing.assert_allclose(M[:2, 3], -robot.home_pose[:2], atol=1e-7)
    assert (
        by_path(cmds, "set_property")["/Cameras/default/rotated/<object>"]["property"] == "position"
    )


def test_write_html_default_path_and_size(runs):
    out = va.write_html(runs["nn_force"])
    assert out == runs["nn_force"] / va.DEFAULT_HTML_NAME
    assert 0.5e6 < out.stat().st_size < 3e6  # ~0.85 MB of inlined viewer + the animation


def test_cli_default_html_and_errors(runs, tmp_path, capsys):
    d = runs["free_to_contact"]
    target = d / va.DEFAULT_HTML_NAME
    target.unlink(missing_ok=True)
    assert cli_main(["animate", str(d)]) == 0
    assert target.is_file()
    assert "self-contained" in capsys.readouterr().out
    assert cli_main(["animate", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and "missing" in err and "\n" not in err
    assert cli_main(["animate", str(tmp_path)]) == 2  # exists but is not a run
    err = capsys.readouterr().err.strip()
    assert "not a complete ccrobot run directory" in err and "\n" not in err


def test_animate_run_argument_errors(runs, tmp_path):
    with pytest.raises(ConfigError, match="html=PATH, live=True or a viewer"):
        va.animate_run(runs["nn_force"])
    with pytest.raises(ConfigError, match="fps"):
        va.animate_run(runs["nn_force"], html=tmp_path / "a.html", fps=0)
    with pytest.raises(OutputError):
        va.animate_run(tmp_path / "nope", html=tmp_path / "a.html")
    with pytest.raises(CcrobotError):
        va.animate_run(tmp_path, html=tmp_path / "a.html")


def test_recording_window_replays_into_static_html():
    import meshcat.geometry as mg

    vis = va.recording_visualizer("t", "caption <b>", {"k": "</script>"})
    vis["a/b"].set_object(mg.Box([0.1, 0.2, 0.3]))
    (cmd,) = vis.window.decoded_commands()
    assert cmd["type"] == "set_object" and cmd["path"] == "/meshcat/a/b"
    page = vis.static_html()
    assert "caption &lt;b&gt;" in page and "<\\/script>" in page
    assert decode(page) == [cmd]


# ----------------------------------------------------------------------------- live viewer
def _listening(port: int) -> list[str]:
    psutil = pytest.importorskip("psutil")
    return [
        c.laddr.ip
        for c in psutil.Process().net_connections(kind="inet")
        if c.status == "LISTEN" and c.laddr.port == port
    ]


async def _scene_over_websocket(ws_url: str) -> list[dict]:
    import tornado.websocket

    conn = await tornado.websocket.websocket_connect(ws_url, connect_timeout=5)
    msgs = []
    try:
        while True:
            try:
                raw = await asyncio.wait_for(conn.read_message(), timeout=0.5)
            except asyncio.TimeoutError:
                break
            if raw is None:
                break
            msgs.append(umsgpack.unpackb(raw))  # the server sends the whole scene tree on connect
    finally:
        conn.close()
    return msgs


def test_live_viewer_binds_loopback_only(runs):
    res = va.animate_run(runs["nn_force"], live=True, block=False)
    try:
        assert res.server is not None and res.url is not None
        url = urllib.request.urlparse(res.url)
        assert url.hostname == "127.0.0.1"
        addrs = res.server.listening_addresses()
        assert {a[0] for a in addrs} == {"127.0.0.1"}
        assert url.port in {a[1] for a in addrs}
        for _, port in addrs:  # the OS agrees: only loopback listeners on these ports
            assert _listening(port) == ["127.0.0.1"]
        with urllib.request.urlopen(res.url, timeout=5) as resp:  # loopback only
            assert b"MeshCat" in resp.read()
        # a browser's WebSocket receives the scene: the robot's links and the animation
        msgs = asyncio.run(_scene_over_websocket(f"ws://127.0.0.1:{url.port}/"))
        paths = {m["path"] for m in msgs if m["type"] == "set_object"}
        assert "/meshcat/ccrobot/robot/platform/visual_0" in paths
        assert any(m["type"] == "set_animation" for m in msgs)
        assert res.n_frames == 30
    finally:
        res.close()
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline and any(_listening(p) for _, p in addrs):
        time.sleep(0.05)
    assert not any(_listening(p) for _, p in addrs)


def test_floor_plate_face_on_the_tilted_floor():
    """delta_nn's floor (normal (sin 10°, 0, cos 10°)): the plate's x axis is the normal, its face on it."""
    run = run_scenario(load_scenario("delta_nn", {"duration": 0.005}), check=False)
    scene = vs.RunScene(run)
    T, (thickness, length, width) = scene.wall_transform()
    a = math.radians(10.0)
    n = np.array([math.sin(a), 0.0, math.cos(a)])
    np.testing.assert_allclose(T[:3, 0], n, atol=1e-12)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)  # a rotation
    face = T[:3, 3] + 0.5 * thickness * n
    assert float(n @ face) == pytest.approx(float(run.config["environment.wall_offset"]), abs=1e-12)
    assert length == width > 0


# ----------------------------------------------------------------------------- spatial robots
@pytest.fixture(scope="module")
def spatial_pages(tmp_path_factory) -> dict[str, tuple[object, list[dict]]]:
    """0.3 s of delta_nn (x y z, a tilted floor) and ankle_nn (roll pitch, a toe pad): the run
    and the decoded commands of its page."""
    base = tmp_path_factory.mktemp("viz_spatial")
    out = {}
    for name in ("delta_nn", "ankle_nn"):
        # numpy engine: 0.3 s costs ~4 s, and no compilation of two more structures
        d = write_run(run(load_scenario(name, {"duration": 0.3}), engine="numpy"), base / name)
        html = base / f"{name}.html"
        assert cli_main(["animate", str(d), "--html", str(html)]) == 0
        out[name] = (load_run(d), decode(html.read_text(encoding="utf-8")))
    return out


def _line(cmds: list[dict], name: str) -> np.ndarray:
    obj = by_path(cmds, "set_object")[f"/meshcat/ccrobot/trajectory/{name}"]["object"]
    arr = obj["geometries"][0]["data"]["attributes"]["position"]["array"]
    return np.frombuffer(arr.data, dtype=np.float32).reshape(-1, 3).astype(float)


def _rotation(quat: list[float]) -> np.ndarray:
    x, y, z, w = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_delta_paths_task_point_and_force_arrow_are_in_3d(spatial_pages):
    """The Delta's task is the tool point (x y z): the paths are its logged coordinates, z
    included (float32, 1e-6 m); the arrow's x axis is the 3-D contact force F/|F| (1e-5)."""
    res, cmds = spatial_pages["delta_nn"]
    log = res.log
    for name, key in (("desired", "xd"), ("commanded", "xc"), ("actual", "x")):
        pts = _line(cmds, name)
        np.testing.assert_allclose(pts[0], log[key][0], atol=1e-6)
        np.testing.assert_allclose(pts[-1], log[key][-1], atol=1e-6)
    assert np.ptp(_line(cmds, "actual")[:, 2]) > 1e-4  # z moves: the floor is tilted
    tr = tracks(cmds)
    rows = frame_rows(log["t"], FPS)
    np.testing.assert_allclose(
        tr["/meshcat/ccrobot/robot/task_point"][".position"], log["x"][rows], atol=1e-6
    )
    F = log["F"][rows]
    k = int(np.argmax(np.linalg.norm(F, axis=1)))
    assert abs(F[k, 0]) > 0.1 and abs(F[k, 2]) > 1.0  # along the tilted normal
    R = _rotation(tr["/meshcat/ccrobot/force"][".quaternion"][k])
    np.testing.assert_allclose(R[:, 0], F[k] / np.linalg.norm(F[k]), atol=1e-5)
    np.testing.assert_allclose(
        tr["/meshcat/ccrobot/force"][".position"][k], log["x"][rows[k]], atol=1e-6
    )
    home = ccrobot.load_robot("delta").home_pose
    M = matrix(by_path(cmds, "set_transform")["/meshcat/ccrobot"])
    np.testing.assert_allclose(M[:3, 3], [-home[0], -home[1], 0.0], atol=1e-7)


def test_ankle_paths_are_the_toe_pointer_of_its_roll_and_pitch(spatial_pages):
    """An angles-only task is drawn by a pointer L (1, 0, −1)/√2 in the foot frame. The foot's
    rpy is exactly (roll, pitch, 0), its frame origin the fixed U-joint centre, so the tip is
    p₀ + R_y(pitch) R_x(roll) L (1, 0, −1)/√2, built here by hand (1e-6 m, float32); the
    task point follows the foot frame's own placement and the pad's spring runs from the
    rest pose's tip to it."""
    res, cmds = spatial_pages["ankle_nn"]
    robot = ccrobot.load_robot("ankle")
    L = robot.characteristic_length

    def tip(roll, pitch):
        cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
        Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        return Ry @ Rx @ (L * np.array([1.0, 0.0, -1.0]) / math.sqrt(2.0))

    log = res.log
    scene = vs.RunScene(res)
    origin = scene.robot_scene.placements(robot.q_home)[1][:3, 3]
    for name, key in (("desired", "xd"), ("commanded", "xc"), ("actual", "x")):
        pts = _line(cmds, name)
        for j, row in ((0, 0), (-1, len(log["t"]) - 1)):
            np.testing.assert_allclose(pts[j], origin + tip(*log[key][row]), atol=1e-6)
    tr = tracks(cmds)
    rows = frame_rows(log["t"], FPS)
    want = np.array([origin + tip(*log["x"][r]) for r in rows])
    np.testing.assert_allclose(
        tr["/meshcat/ccrobot/robot/task_point"][".position"], want, atol=1e-6
    )
    assert np.ptp(want[:, 1]) > 1e-3  # roll moves the tip sideways
    rest = origin + tip(*res.config["environment.rest_pose"])
    np.testing.assert_allclose(
        tr["/meshcat/ccrobot/environment/spring"][".position"],
        np.tile(rest, (len(rows), 1)),
        atol=1e-6,
    )
    np.testing.assert_allclose(
        [s[0] for s in tr["/meshcat/ccrobot/environment/spring"][".scale"]],
        np.linalg.norm(want - rest, axis=1),
        atol=1e-6,
    )
    # moments are not drawn: the arrow has zero length
    assert max(v[0] for v in tr["/meshcat/ccrobot/force/shaft"][".scale"]) <= 1e-6
