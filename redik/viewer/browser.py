"""Headless Chromium, driven over the DevTools protocol, to render viewer pages to PNG.

Chromium talks the protocol over two pipes (``--remote-debugging-pipe``:
it reads commands on fd 3 and writes replies on fd 4, NUL-separated JSON),
so this needs no websocket client and no network port (POSIX only). The tests render
live and static pages with it, and ``redik view --screenshot`` uses it to
write the pictures under ``notebooks/assets/``.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

from ..errors import ViewerError

# No GPU on a headless machine: WebGL runs on SwiftShader. Without the
# background-networking flags Chromium tries to reach Google's hosts at start.
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--no-first-run",
    "--hide-scrollbars",
    "--mute-audio",
)
_EXECUTABLES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """The Chromium executable: ``$REDIK_CHROMIUM``, else the first of the usual names on PATH."""
    named = os.environ.get("REDIK_CHROMIUM")
    if named:
        return named if shutil.which(named) else None
    return next((path for path in map(shutil.which, _EXECUTABLES) if path), None)


class Chromium:
    """One headless Chromium process with a fresh profile; close it (or use ``with``).

    Args:
        executable: the browser to run (default: `find_chromium`).
        timeout: seconds any single protocol call may take.
    """

    def __init__(self, executable: str | None = None, timeout: float = 60.0) -> None:
        path = executable or find_chromium()
        if path is None:
            raise ViewerError(
                "no Chromium found: install it (apt-get install chromium) or set REDIK_CHROMIUM"
            )
        self.timeout = timeout
        self._profile = tempfile.mkdtemp(prefix="redik-chromium-")
        self._next_id = 0
        self._buffer = b""
        to_browser_read, self._to_browser = os.pipe()
        self._from_browser, from_browser_write = os.pipe()
        self._log = tempfile.TemporaryFile()  # noqa: SIM115 (lives as long as the browser)
        # The shell moves the pipes from stdin/stdout to the fds 3 and 4 that
        # --remote-debugging-pipe reads and writes; Chromium's output goes to the log.
        self._process = subprocess.Popen(
            ["/bin/sh", "-c", 'exec 3<&0 4>&1 </dev/null >&2 "$@"', "sh", path, *FLAGS,
             "--remote-debugging-pipe", f"--user-data-dir={self._profile}", "about:blank"],
            stdin=to_browser_read,
            stdout=from_browser_write,
            stderr=self._log,
        )  # fmt: skip
        os.close(to_browser_read)
        os.close(from_browser_write)
        try:
            self.call("Browser.getVersion")
        except ViewerError:
            self.close()
            raise

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop the browser and remove its profile."""
        if self._process.poll() is None:
            try:
                self.call("Browser.close", timeout=10.0)
                self._process.wait(timeout=10.0)
            except (ViewerError, subprocess.TimeoutExpired):
                self._process.kill()
                self._process.wait()
        for fd in (self._to_browser, self._from_browser):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._log.close()
        shutil.rmtree(self._profile, ignore_errors=True)

    def call(
        self, method: str, params: dict[str, Any] | None = None, session: str | None = None,
        timeout: float | None = None,
    ) -> dict[str, Any]:  # fmt: skip
        """Send one protocol command and return its result; events in between are dropped."""
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params or {}}
        if session is not None:
            message["sessionId"] = session
        try:
            os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        except OSError as exc:
            raise ViewerError(f"Chromium is not running ({exc}); its log: {self.log()}") from exc
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while True:
            reply = self._receive(deadline, method)
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise ViewerError(f"{method} failed: {reply['error'].get('message', reply['error'])}")
                return dict(reply.get("result", {}))

    def _receive(self, deadline: float, method: str) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            remaining = deadline - time.monotonic()
            ready, _, _ = select.select([self._from_browser], [], [], max(remaining, 0.0))
            if not ready:
                raise ViewerError(f"Chromium did not answer {method} in time")
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise ViewerError(f"Chromium exited during {method}; its log: {self.log()}")
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return dict(json.loads(message))

    def log(self, limit: int = 2000) -> str:
        """The end of Chromium's own output, for error messages."""
        self._log.seek(0)
        return self._log.read().decode(errors="replace")[-limit:]

    def open(self, url: str, width: int = 1280, height: int = 800) -> Tab:
        """A new tab of ``width`` x ``height`` CSS pixels (scale 1) showing ``url``, loaded."""
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        tab = Tab(self, session)
        tab.call(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
        )
        tab.navigate(url)
        return tab


class Tab:
    """One page of a `Chromium`."""

    def __init__(self, browser: Chromium, session: str) -> None:
        self.browser = browser
        self.session = session

    def call(self, method: str, params: dict[str, Any] | None = None) -> dict[str, Any]:
        """A protocol command addressed to this page."""
        return self.browser.call(method, params, self.session)

    def navigate(self, url: str) -> None:
        """Load ``url`` and wait until its document has loaded."""
        self.call("Page.navigate", {"url": url})
        self.wait_for('document.readyState === "complete" && location.href !== "about:blank"')

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression (promises are awaited)."""
        reply = self.call(
            "Runtime.evaluate", {"expression": expression, "awaitPromise": True, "returnByValue": True}
        )
        if "exceptionDetails" in reply:
            details = reply["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise ViewerError(f"JavaScript error in {expression[:80]!r}: {text}")
        return reply["result"].get("value")

    def wait_for(self, condition: str, timeout: float | None = None) -> None:
        """Wait until a JavaScript condition holds (errors while it is evaluated count as false)."""
        limit = 1000.0 * (self.browser.timeout if timeout is None else timeout)
        waited = self.evaluate(
            "new Promise((resolve) => { const start = performance.now(); (function poll() {"
            f" let ok = false; try {{ ok = Boolean({condition}); }} catch (error) {{}}"
            f" if (ok) resolve(true); else if (performance.now() - start > {limit}) resolve(false);"
            " else setTimeout(poll, 20); })(); })"
        )
        if not waited:
            raise ViewerError(f"timed out waiting for {condition!r}")

    def frames(self, count: int = 2) -> None:
        """Let the page draw ``count`` animation frames."""
        self.evaluate(
            f"new Promise((resolve) => {{ let left = {int(count)}; (function next() {{"
            " if (left-- <= 0) resolve(true); else requestAnimationFrame(next); })(); })"
        )

    def screenshot(self) -> bytes:
        """The page as PNG bytes, after two more frames have been drawn."""
        self.frames()
        data = self.call("Page.captureScreenshot", {"format": "png"})["data"]
        return base64.b64decode(data)

    def close(self) -> None:
        """Close the page."""
        self.call("Page.close")


def render(url: str, path: str | os.PathLike[str], width: int = 1280, height: int = 800,
           ready: str = "true", script: str | None = None) -> Path:  # fmt: skip
    """Render a page to a PNG file with a throw-away Chromium; returns the path.

    ``ready`` is a JavaScript condition to wait for, ``script`` runs before the
    picture is taken.
    """
    with Chromium() as browser:
        tab = browser.open(url, width, height)
        tab.wait_for(ready)
        if script:
            tab.evaluate(script)
        png = tab.screenshot()
    out = Path(path)
    out.write_bytes(png)
    return out
