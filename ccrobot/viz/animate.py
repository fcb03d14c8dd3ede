"""Animate a run directory with meshcat: a self-contained HTML file or a live viewer.

* :func:`write_html` records the meshcat command stream of the scene and its
  animation (no server, no network) and writes one offline HTML file: the
  meshcat viewer JavaScript is inlined and every command is embedded as
  base64 msgpack, decoded synchronously in order. The page also carries a
  JSON summary of the scene (``<script id="ccrobot-scene">``: robot, links,
  visual sizes, environment).
* ``live=True`` serves the viewer from this process with
  :class:`LocalMeshcatServer`, bound to 127.0.0.1 only.

Why not ``meshcat.Visualizer(zmq_url=None)``: meshcat 0.3.2 starts
``meshcat.servers.zmqserver`` in a subprocess whose ZMQ socket binds
``tcp://127.0.0.1`` but whose HTTP/WebSocket server calls tornado's
``Application.listen(port)`` without an address, which listens on every
interface (0.0.0.0 and ::). :class:`LocalMeshcatServer` runs the same bridge
with an application whose ``listen`` always passes ``address="127.0.0.1"``.
"""

from __future__ import annotations

import base64
import contextlib
import html as html_lib
import io
import json
import math
import re
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ccrobot.errors import CcrobotError, ConfigError, OutputError
from ccrobot.viz.scene import RunScene, SceneOptions, meshcat_module

#: The only address the live viewer listens on.
LOOPBACK = "127.0.0.1"
#: Default frame rate of the animation [1/s].
DEFAULT_FPS = 30.0
#: File name of the default HTML output inside a run directory.
DEFAULT_HTML_NAME = "animation.html"


# --------------------------------------------------------------------------- offline recording
class RecordingWindow:
    """A meshcat "window" that keeps the command stream instead of sending it to a server.

    ``meshcat.Visualizer(window=RecordingWindow())`` behaves like a connected
    visualizer; :meth:`get_scene` (what ``Visualizer.static_html()`` calls)
    returns a self-contained HTML page replaying the commands.

    Args:
        title: Page title.
        caption: One line shown over the viewer (plain text).
        summary: JSON-serialisable scene description embedded in the page.
        float_precision: ``"single"`` packs floats as float32 (halves the
            animation size; 1e-7 relative precision is far below a pixel).
    """

    def __init__(
        self,
        title: str = "ccrobot",
        caption: str = "",
        summary: dict[str, Any] | None = None,
        float_precision: str = "single",
    ):
        if float_precision not in ("single", "double"):
            raise ConfigError(f"float_precision={float_precision!r}: must be 'single' or 'double'")
        self.title = title
        self.caption = caption
        self.summary = dict(summary or {})
        self.float_precision = float_precision
        self.commands: list[bytes] = []

    def send(self, command: Any) -> None:
        import umsgpack

        self.commands.append(
            umsgpack.packb(command.lower(), force_float_precision=self.float_precision)
        )

    def decoded_commands(self) -> list[dict[str, Any]]:
        """The recorded commands as dictionaries (for inspection and tests)."""
        import umsgpack

        return [umsgpack.unpackb(c) for c in self.commands]

    def get_scene(self) -> str:
        """The offline HTML page (viewer JavaScript inlined, commands embedded)."""
        js = (_viewer_root() / "main.min.js").read_text(encoding="utf-8")
        if "</script" in js.lower():  # would end the inline <script> early
            raise CcrobotError("meshcat's main.min.js contains '</script' and cannot be inlined")
        cmds = ",\n".join(json.dumps(base64.b64encode(c).decode("ascii")) for c in self.commands)
        summary = json.dumps(self.summary, indent=1).replace("</", "<\\/")
        return _PAGE.format(
            title=html_lib.escape(self.title),
            caption=html_lib.escape(self.caption),
            mainjs=js,
            summary=summary,
            commands=cmds,
        )

    def close(self) -> None:
        """Nothing to release (symmetry with live windows)."""


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#ccrobot-caption {{ position: absolute; left: 8px; bottom: 8px; padding: 4px 8px;
  background: rgba(255, 255, 255, 0.8); border-radius: 4px; font-size: 13px; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="ccrobot-caption">{caption}</div>
<script>
{mainjs}
</script>
<script type="application/json" id="ccrobot-scene">
{summary}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var ccrobotCommands = [
{commands}
];
for (var i = 0; i < ccrobotCommands.length; i++) {{
  var raw = atob(ccrobotCommands[i]);
  var bytes = new Uint8Array(raw.length);
  for (var j = 0; j < raw.length; j++) {{ bytes[j] = raw.charCodeAt(j); }}
  viewer.handle_command_bytearray(bytes);
}}
</script>
</body>
</html>
"""


def _viewer_root() -> Path:
    """meshcat's bundled viewer (``meshcat/viewer/dist``, what its server serves as ``/static``)."""
    meshcat = meshcat_module()

    return (Path(meshcat.__file__).resolve().parent / "viewer" / "dist").resolve()


def recording_visualizer(
    title: str = "ccrobot", caption: str = "", summary: dict[str, Any] | None = None
) -> Any:
    """A ``meshcat.Visualizer`` backed by a :class:`RecordingWindow` (no server)."""
    meshcat = meshcat_module()

    return meshcat.Visualizer(window=RecordingWindow(title, caption, summary))


# --------------------------------------------------------------------------- live server
def _bridge_class() -> type:
    """meshcat's ZMQ/WebSocket bridge with its HTTP server pinned to :data:`LOOPBACK`."""
    import warnings

    import tornado.web

    with warnings.catch_warnings():  # meshcat imports pyzmq's deprecated zmq.eventloop.ioloop
        warnings.simplefilter("ignore", DeprecationWarning)
        from meshcat.servers import zmqserver as zs

    class _LoopbackApplication(tornado.web.Application):
        def __init__(self, handlers: list, address: str):
            super().__init__(handlers)
            self.address = address
            self.http_servers: list[Any] = []

        def listen(self, port: int, address: str | None = None, **kwargs: Any) -> Any:  # type: ignore[override]
            # meshcat calls listen(port) without an address (= all interfaces); never allow that
            server = super().listen(port, address=self.address, **kwargs)
            self.http_servers.append(server)
            return server

    class _LoopbackBridge(zs.ZMQWebSocketBridge):
        def make_app(self) -> tornado.web.Application:
            return _LoopbackApplication(
                [
                    (
                        r"/static/(.*)",
                        zs.StaticFileHandlerNoCache,
                        {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML},
                    ),
                    (r"/", zs.WebSocketHandler, {"bridge": self}),
                ],
                self.host,
            )

    return _LoopbackBridge


class LocalMeshcatServer:
    """A meshcat viewer server on 127.0.0.1, running in a background thread of this process.

    The ZMQ command socket binds ``tcp://127.0.0.1:<port>`` (ports from 6000)
    and the HTTP/WebSocket server listens on ``127.0.0.1:<port>`` (from 7000)
    only. Use as a context manager or call :meth:`close`.

    Args:
        timeout: Seconds to wait for the server to start.

    Raises:
        OutputError: the server did not start (no free port, ...).
    """

    def __init__(self, *, timeout: float = 10.0):
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._bridge: Any = None
        self._clients: list[Any] = []
        self._thread = threading.Thread(target=self._serve, name="ccrobot-meshcat", daemon=True)
        self._thread.start()
        if not self._ready.wait(timeout):
            raise OutputError(f"the meshcat server did not start within {timeout:g} s")
        if self._error is not None:
            raise OutputError(
                f"cannot start the meshcat server on {LOOPBACK} ({self._error})"
            ) from None
        self.zmq_url: str = self._bridge.zmq_url
        self.web_url: str = self._bridge.web_url
        self.port: int = int(self._bridge.fileserver_port)
        exposed = [a for a in self.listening_addresses() if a[0] != LOOPBACK]
        if exposed:  # defence in depth: never leave a non-loopback listener running
            self.close()
            raise OutputError(
                f"the meshcat server listened on {exposed}; only {LOOPBACK} is allowed"
            )

    def _serve(self) -> None:
        import asyncio

        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            self._bridge = _bridge_class()(host=LOOPBACK)
        except BaseException as exc:  # reported to the constructor's thread
            self._error = exc
            self._ready.set()
            loop.close()
            return
        self._ready.set()
        try:
            self._bridge.ioloop.start()
        finally:
            for server in self._bridge.app.http_servers:
                server.stop()
            for ws in list(self._bridge.websocket_pool):
                ws.close()
            self._bridge.zmq_stream.close(linger=0)
            loop.close()

    @property
    def url(self) -> str:
        """The viewer page, ``http://127.0.0.1:<port>/static/``."""
        return self.web_url

    def listening_addresses(self) -> list[tuple[str, int]]:
        """``(host, port)`` of every socket this server listens on (HTTP and ZMQ)."""
        out: list[tuple[str, int]] = []
        for server in self._bridge.app.http_servers:
            for sock in getattr(server, "_sockets", {}).values():
                host, port = sock.getsockname()[:2]
                out.append((str(host), int(port)))
        import zmq

        endpoint = self._bridge.zmq_socket.getsockopt(zmq.LAST_ENDPOINT).decode()
        host, port = endpoint.rsplit("//", 1)[1].rsplit(":", 1)
        out.append((host, int(port)))
        return out

    def visualizer(self) -> Any:
        """A ``meshcat.Visualizer`` connected to this server."""
        meshcat = meshcat_module()

        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL; we print our own
            vis = meshcat.Visualizer(zmq_url=self.zmq_url)
        self._clients.append(vis)
        return vis

    def close(self) -> None:
        """Stop serving and release the sockets (idempotent)."""
        import zmq

        for vis in self._clients:
            with contextlib.suppress(zmq.ZMQError):
                vis.window.zmq_socket.close(linger=0)
        self._clients.clear()
        if self._thread.is_alive() and self._bridge is not None:
            self._bridge.ioloop.add_callback(self._bridge.ioloop.stop)
            self._thread.join(timeout=10.0)

    def __enter__(self) -> LocalMeshcatServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --------------------------------------------------------------------------- animation
@dataclass
class AnimationResult:
    """What :func:`animate_run` produced.

    Attributes:
        run_dir: The animated run.
        html: The written HTML file, if any.
        url: The live viewer URL, if any.
        n_frames: Animation frames.
        fps: Frame rate [1/s].
        server: The live server when ``block=False`` (close it with :meth:`close`).
    """

    run_dir: Path
    html: Path | None
    url: str | None
    n_frames: int
    fps: float
    server: LocalMeshcatServer | None = None

    def close(self) -> None:
        if self.server is not None:
            self.server.close()
            self.server = None


def _load(run_dir: str | Path) -> Any:
    from ccrobot.experiments.runner import load_run

    d = Path(run_dir)
    if not d.is_dir():
        raise OutputError(f"{d}: no such run directory")
    return load_run(d)


def draw_animation(vis: Any, scene: RunScene, fps: float, *, loop: bool = False) -> int:
    """Draw ``scene`` into ``vis`` and attach its animation (log decimated to ``fps``).

    Returns:
        The number of frames.
    """
    Animation = meshcat_module().animation.Animation

    scene.draw(vis)
    rows = scene.sample_indices(fps)
    anim = Animation(default_framerate=fps)
    for frame, k in enumerate(rows):
        with anim.at_frame(vis, frame) as target:
            scene.pose(target, int(k))
    vis.set_animation(anim, play=True, repetitions=math.inf if loop else 1)
    return len(rows)


def _caption(scene: RunScene) -> str:
    return (
        f"{scene.run.config.name} · {scene.robot.name} · environment {scene.env_kind} · "
        f"green x_d, red x_c, black x · arrow F on the environment ({scene.force_scale:g} m/N) · "
        "Open Controls → Animations to replay"
    )


_REMOTE = re.compile(
    r"""(?:\b(?:src|href|action|poster|data)\s*=\s*["']?\s*(?:https?:)?//)"""  # attributes
    r"""|(?:url\(\s*["']?\s*(?:https?:)?//)"""  # CSS url()
    r"""|(?:@import\s+["']?(?:https?:)?//)"""
    r"""|(?:\b(?:fetch|importScripts)\(\s*["'`](?:https?:)?//)""",
    re.IGNORECASE,
)


def remote_references(page: str) -> list[str]:
    """Places where an HTML page would load something over the network.

    Looks for ``src=``/``href=``/``action=``/``poster=``/``data=`` attributes,
    CSS ``url()`` and ``@import``, ``fetch()``/``importScripts()`` whose
    target is ``http://``, ``https://`` or protocol-relative ``//``. XML
    namespace strings such as ``"http://www.w3.org/1999/xhtml"`` (in three.js)
    are identifiers, not resources, and do not match.

    Returns:
        Up to 60 characters of context around each match.
    """
    return [page[max(0, m.start() - 20) : m.end() + 40] for m in _REMOTE.finditer(page)]


def _check_self_contained(page: str) -> None:
    bad = remote_references(page)
    if bad:
        raise CcrobotError(f"internal: the animation page references remote resources: {bad[:3]}")


def animate_run(
    run_dir: str | Path,
    *,
    html: str | Path | None = None,
    live: bool = False,
    fps: float = DEFAULT_FPS,
    viewer: Any = None,
    block: bool = True,
    loop: bool = False,
    options: SceneOptions | None = None,
) -> AnimationResult:
    """Animate a run: write an offline HTML file and/or show it in a live viewer.

    Args:
        run_dir: A run directory (``ccrobot run --out DIR``).
        html: Write a self-contained HTML file here.
        live: Serve a viewer on 127.0.0.1 (:class:`LocalMeshcatServer`) and print its URL.
        fps: Animation frame rate; the log is decimated to it [1/s].
        viewer: Draw into this ``meshcat.Visualizer`` instead of starting a server.
        block: With ``live``, serve until Ctrl-C; ``False`` returns at once with
            the server in the result (the caller closes it).
        loop: Repeat the animation forever instead of playing it once.
        options: Scene appearance.

    Returns:
        An :class:`AnimationResult`.

    Raises:
        ConfigError: nothing to do, or a bad ``fps``.
        OutputError: ``run_dir`` is missing, or ``html`` cannot be written.
        CcrobotError: ``run_dir`` is not a complete run directory.
    """
    if html is None and not live and viewer is None:
        raise ConfigError("animate_run needs html=PATH, live=True or a viewer")
    if not (math.isfinite(fps) and fps > 0):
        raise ConfigError(f"fps={fps}: must be a finite number > 0")
    d = Path(run_dir)
    scene = RunScene(_load(d), options=options)
    n_frames = 0
    out: Path | None = None
    if html is not None:
        out = _write_page(scene, Path(html), fps, loop)
        n_frames = len(scene.sample_indices(fps))
    server: LocalMeshcatServer | None = None
    url: str | None = None
    if viewer is None and live:
        server = LocalMeshcatServer()
        viewer = server.visualizer()
    if viewer is not None:
        n_frames = draw_animation(viewer, scene, fps, loop=loop)
        url = server.url if server is not None else None
    result = AnimationResult(d, out, url, n_frames, float(fps), server)
    if server is not None:
        print(f"meshcat viewer for {d}: {server.url}  (listening on {LOOPBACK} only)", flush=True)
        if block:
            print("serving; press Ctrl-C to stop", flush=True)
            _serve_until_interrupted(result)
    return result


def _serve_until_interrupted(result: AnimationResult) -> None:
    """Sleep until Ctrl-C (SIGINT), then close the server: its ports are free on return.

    A second Ctrl-C while the sockets close is ignored (then the previous
    handler is restored), so an impatient double Ctrl-C still stops cleanly.
    """
    import signal

    previous: Any = None
    try:
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        if threading.current_thread() is threading.main_thread():
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        print("stopped", flush=True)
    finally:
        try:
            result.close()
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)


def _write_page(scene: RunScene, out: Path, fps: float, loop: bool) -> Path:
    summary = scene.summary()
    summary["fps"] = float(fps)
    vis = recording_visualizer(f"ccrobot · {scene.run.config.name}", _caption(scene), summary)
    draw_animation(vis, scene, fps, loop=loop)
    page = vis.static_html()
    _check_self_contained(page)
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        if out.is_dir() or (out.exists() and not out.is_file()):
            # never replace a directory or a device (/dev/full) by a page
            raise OutputError(
                f"{out}: exists and is not a regular file; choose another --html FILE"
            )
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(page, encoding="utf-8")
        tmp.replace(out)
    except OSError as exc:
        if isinstance(exc, OutputError):
            raise
        with contextlib.suppress(OSError):
            tmp.unlink()  # a partial page (disk full) is not left behind
        raise OutputError.from_os_error(out, exc, "write the animation", "--html FILE") from None
    return out


def write_html(
    run_dir: str | Path, out_html: str | Path | None = None, *, fps: float = DEFAULT_FPS
) -> Path:
    """Write the self-contained animation page of a run (default ``RUN_DIR/animation.html``).

    Returns:
        The path written.
    """
    d = Path(run_dir)
    target = Path(out_html) if out_html is not None else d / DEFAULT_HTML_NAME
    res = animate_run(d, html=target, fps=fps)
    if res.html is None:  # cannot happen: html was given
        raise CcrobotError(f"{d}: no animation written")
    return res.html


__all__ = [
    "DEFAULT_FPS",
    "DEFAULT_HTML_NAME",
    "LOOPBACK",
    "AnimationResult",
    "LocalMeshcatServer",
    "RecordingWindow",
    "animate_run",
    "draw_animation",
    "recording_visualizer",
    "remote_references",
    "write_html",
]
