"""meshcat's self-contained HTML page, built in this process: no server, no socket.

A meshcat server keeps the scene as a tree of nodes, each holding the last
``set_object``, its ``set_property`` values since, its last ``set_transform`` and
``set_animation``, every one as the msgpack bytes it was sent. Its static export
(``get_scene``, behind ``Visualizer.static_html()``) walks that tree and writes one
page: the viewer's ``main.min.js`` inlined, then one ``fetch("data:...base64")``
per stored command, handed to ``viewer.handle_command_bytearray``.

:class:`SceneRecorder` is a meshcat "window" (what ``meshcat.Visualizer`` sends its
commands to) that applies the commands to the same tree, with the same rules as
``meshcat.servers.zmqserver.ZMQWebSocketBridge.handle_zmq``, and :func:`static_page`
writes the same page. So ``meshcat.Visualizer(window=SceneRecorder())`` takes every
drawing call (ours and Pinocchio's ``MeshcatVisualizer``), and its
``static_html()`` returns what a server would have, without starting one.
"""

from __future__ import annotations

import base64
import functools
import html
import os
import re
from collections.abc import Iterable, Iterator

import umsgpack

from planar_redundant.viz._meshcat import meshcat
from planar_redundant.viz.server import ViewerError

__all__ = ["SceneRecorder", "scene_commands", "static_page", "viewer_javascript"]

# The page of meshcat.servers.zmqserver's get_scene (meshcat 0.3.2), with the same layout.
_PAGE = """
                <!DOCTYPE html>
                <html>
                    <head> <meta charset=utf-8> <title>{title}</title> </head>
                    <body>
                        <div id="meshcat-pane">
                        </div>
                        <script>
                            {javascript}
                        </script>
                        <script>
                            var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
                            {commands}
                        </script>
                         <style>
                            body {{margin: 0; background: {background}; }}
                            #meshcat-pane {{
                                width: 100vw;
                                height: 100vh;
                                overflow: hidden;
                            }}
                        </style>
                        <script id="embedded-json"></script>
                    </body>
                </html>
            """

_COMMAND = """
fetch("data:application/octet-binary;base64,{}")
    .then(res => res.arrayBuffer())
    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));
    """


@functools.lru_cache(maxsize=1)
def viewer_javascript() -> str:
    """meshcat's viewer (``meshcat/viewer/dist/main.min.js`` of the installed package), read once."""
    path = os.path.join(meshcat.viewer_assets_path(), "dist", "main.min.js")
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError as exc:
        raise ViewerError(f"meshcat's viewer JavaScript cannot be read: {exc}") from None


class _Node(dict):
    """One node of the scene tree: children by name and the commands that set it (msgpack bytes)."""

    __slots__ = ("animation", "object", "properties", "transform")

    def __init__(self) -> None:
        super().__init__()
        self.object: bytes | None = None
        self.properties: list[bytes] = []
        self.transform: bytes | None = None
        self.animation: bytes | None = None

    def find(self, path: list[str]) -> _Node:
        node = self
        for name in path:
            node = node.setdefault(name, _Node())
        return node

    def walk(self) -> Iterator[_Node]:
        yield self
        for child in self.values():
            yield from child.walk()


class SceneRecorder:
    """A meshcat window that keeps the scene in memory, as a meshcat server would.

    Example::

        recorder = SceneRecorder()
        vis = meshcat.Visualizer(window=recorder)   # starts nothing
        vis["/meshcat/box"].set_object(meshcat.geometry.Box([1, 1, 1]))
        html = vis.static_html()                    # the page a server would give

    Attributes:
        commands_sent: Commands received so far.
    """

    web_url = ""
    zmq_url = ""

    def __init__(self, *, title: str = "MeshCat", background: str = "white") -> None:
        self.title = title
        self.background = background
        self.commands_sent = 0
        self._tree = _Node()

    def send(self, command: object) -> None:
        """Apply one meshcat command (anything with ``.lower()`` giving its ``type`` and ``path``)."""
        data = command.lower()  # type: ignore[attr-defined]
        kind = data["type"]
        path = [p for p in data.get("path", "").split("/") if p]
        packed = umsgpack.packb(data)
        self.commands_sent += 1
        if kind == "set_object":
            node = self._tree.find(path)
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            self._tree.find(path).transform = packed
        elif kind == "set_property":
            self._tree.find(path).properties.append(packed)
        elif kind == "set_animation":
            self._tree.find(path).animation = packed
        elif kind == "delete":
            if path:
                self._tree.find(path[:-1]).pop(path[-1], None)
            else:
                self._tree = _Node()
        else:
            raise ViewerError(f"meshcat command {kind!r} cannot be kept in a static page")

    def commands(self) -> list[bytes]:
        """The scene as the msgpack commands that rebuild it, in the server's order (tree walk)."""
        out: list[bytes] = []
        for node in self._tree.walk():
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                out.append(node.animation)
        return out

    def get_scene(self) -> str:
        """The static page (what ``meshcat.Visualizer.static_html()`` asks its window for)."""
        return static_page(self.commands(), title=self.title, background=self.background)

    # The rest of meshcat's window interface: a recorder has no browser to talk to.
    def open(self) -> SceneRecorder:
        raise ViewerError("a static scene has no viewer to open: write it with static_html()")

    def wait(self) -> str:
        return ""

    def get_image(self, *args: object) -> None:
        raise ViewerError("a static scene cannot capture an image: render its HTML in a browser")


def static_page(commands: Iterable[bytes], *, title: str = "MeshCat", background: str = "white") -> str:
    """meshcat's static HTML page: its viewer JavaScript and ``commands`` (msgpack bytes) inlined.

    Args:
        commands: Packed meshcat commands, applied in order when the page loads.
        title: The page title (plain text; escaped here).
        background: CSS colour of the page behind the canvas (seen while the viewer loads).
    """
    script = "".join(_COMMAND.format(base64.b64encode(c).decode("ascii")) for c in commands)
    return _PAGE.format(
        title=html.escape(title), javascript=viewer_javascript(), commands=script, background=html.escape(background)
    )


def scene_commands(html: str) -> list[dict]:
    """The meshcat commands inlined in a static page, decoded (for tests and inspection)."""
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([^"]+)"\)', html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]
