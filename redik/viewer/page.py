"""One self-contained HTML page that holds a meshcat scene and its animation.

meshcat's server can dump its scene as a page, but that page replays its
commands through asynchronous ``fetch`` calls whose order the browser does
not promise. The page here carries the same commands (base64 msgpack) and
the same viewer script, and replays them in order, synchronously, before the
first frame: what the page shows does not depend on timing.
"""

from __future__ import annotations

import html
import json
import re
from functools import cache
from importlib.resources import files

from ..errors import RedikError

# How meshcat's ``get_scene`` writes one command (meshcat/servers/zmqserver.py).
_COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)')

_REPLAY = """
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function (commands) {
    for (const command of commands) {
        const text = atob(command);
        const bytes = new Uint8Array(text.length);
        for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
        viewer.handle_command_bytearray(bytes);
    }
})(%s);
"""

STILL = (
    "viewer.animator.pause(); viewer.animator.seek(viewer.animator.duration);"
    ' viewer.set_property(["Grid"], "visible", false);'
    ' viewer.set_property(["Axes"], "visible", false);'
    ' for (const panel of document.querySelectorAll(".dg.main")) panel.style.display = "none";'
)
"""JavaScript that turns a page into a still: the animation's last frame; no control panel, grid or axes."""

_STYLE = """
body { margin: 0; font-family: sans-serif; }
#meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }
#redik-caption {
    position: absolute; left: 10px; bottom: 10px; max-width: 56vw; padding: 6px 10px;
    background: rgba(255, 255, 255, 0.8); border-radius: 6px; font-size: 13px; line-height: 1.4;
    color: #222; white-space: pre-line; pointer-events: none;
}
"""


def scene_commands(scene_page: str) -> list[str]:
    """The base64 commands, in meshcat's order, of a page from meshcat's ``static_html()``."""
    commands = _COMMAND.findall(scene_page)
    if scene_page.count('fetch("data:') != len(commands) or "handle_command_bytearray" not in scene_page:
        raise RedikError(
            "cannot read the scene from meshcat's static page: its format changed "
            "(redik knows meshcat 0.3's fetch(data:...) commands)"
        )
    return commands


@cache
def _viewer_script() -> str:
    return files("meshcat").joinpath("viewer/dist/main.min.js").read_text(encoding="utf-8")


def compose(commands: list[str], title: str, caption: str | None = None) -> str:
    """A page that draws the scene given by ``commands``, with a title and an optional caption."""
    overlay = f'<div id="redik-caption">{html.escape(caption)}</div>' if caption else ""
    return (
        '<!DOCTYPE html>\n<html>\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
        f'<div id="meshcat-pane"></div>\n{overlay}\n'
        f"<script>{_viewer_script()}</script>\n"
        f"<script>{_REPLAY % json.dumps(commands)}</script>\n</body>\n</html>\n"
    )


def iframe(page: str, height: int) -> str:
    """The page inlined in an ``<iframe srcdoc>``: how a notebook shows it, with no server."""
    return (
        f'<iframe srcdoc="{html.escape(page, quote=True)}" '
        f'style="width: 100%; height: {int(height)}px; border: none"></iframe>'
    )
