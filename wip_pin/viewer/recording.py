"""A Meshcat window with no server: it records the commands it is sent.

``meshcat.Visualizer(window=RecordingWindow())`` accepts every drawing
command (``set_object``, ``set_transform``, ``set_property``,
``set_animation``, ``delete``) and keeps the resulting scene in meshcat's own
scene tree, updated exactly as meshcat's server updates it. The scene then
becomes one self-contained HTML page (:func:`build_static_html`): meshcat's
viewer script inlined, followed by the recorded commands as base64 strings
decoded and applied synchronously in the page. The page makes no network
request (no ``fetch``, not even of ``data:`` URLs, unlike
``Visualizer.static_html``), so it plays from ``file://``.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

import meshcat
import umsgpack
from meshcat.servers.tree import SceneTree, find_node, walk

#: meshcat's viewer script (three.js, msgpack, dat.GUI bundled), inlined in every page.
VIEWER_SCRIPT = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"

#: Float precision of the recorded commands. Single precision halves the
#: animation's size; it resolves positions to 1e-7 of their magnitude (6e-6 m
#: at 50 m), far below a pixel.
FLOAT_PRECISION = "single"

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="generator" content="wip_pin.viewer">
<title>{title}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#wip-caption {{ position: absolute; left: 8px; top: 6px; padding: 4px 8px; font-size: 13px;
  color: #222; background: rgba(255, 255, 255, 0.75); border-radius: 4px; pointer-events: none;
  max-width: calc(100% - 280px); }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="wip-caption">{caption}</div>
<script>
{viewer_script}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var j = 0; j < text.length; j++) {{ bytes[j] = text.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
{after_commands}
}})();
</script>
</body>
</html>
"""


class RecordingWindow:
    """Stand-in for meshcat's ``ViewerWindow`` that records instead of sending.

    Attributes:
        tree: meshcat's scene tree holding the last object, transform,
            properties and animation of every path.
        web_url: None (there is no server).
    """

    web_url = None

    def __init__(self) -> None:
        self.tree = SceneTree()

    def send(self, command) -> None:
        """Record one meshcat command (what meshcat's server does with it)."""
        data = command.lower()
        kind = data["type"]
        path = [p for p in data["path"].split("/") if p]
        packed = umsgpack.packb(data, force_float_precision=FLOAT_PRECISION)
        if kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object = packed
            node.properties = []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        else:
            raise ValueError(f"RecordingWindow cannot record a '{kind}' command")

    def commands(self) -> list[bytes]:
        """The packed commands that rebuild the scene, in meshcat's server order."""
        out: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
        # Animations last: they bind to objects, which must all exist by then.
        out.extend(node.animation for node in walk(self.tree) if node.animation is not None)
        return out

    def open(self) -> RecordingWindow:
        """Nothing to open: there is no server."""
        return self

    def get_scene(self) -> str:
        """The scene as a self-contained HTML page (``Visualizer.static_html()``)."""
        return build_static_html(self)


def build_static_html(window: RecordingWindow, title: str = "MeshCat", caption: str = "", script: str = "") -> str:
    """One self-contained HTML page that rebuilds the recorded scene.

    Args:
        window: The recording.
        title: Page title (plain text).
        caption: Text shown in the page's top-left corner (plain text).
        script: JavaScript run after the scene is built (``viewer`` is defined).

    Returns:
        The HTML text (meshcat's viewer script is about 0.85 MB of it).
    """
    encoded = [base64.b64encode(c).decode("ascii") for c in window.commands()]
    return _PAGE.format(
        title=html.escape(title),
        caption=html.escape(caption),
        viewer_script=VIEWER_SCRIPT.read_text(encoding="utf-8"),
        commands=json.dumps(encoded),
        after_commands=script,
    )


__all__ = ["FLOAT_PRECISION", "VIEWER_SCRIPT", "RecordingWindow", "build_static_html"]
