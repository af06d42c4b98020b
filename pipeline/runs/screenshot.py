"""The work of `quadrl screenshot` (a tool, not a stage, not a test): a PNG of a recording as the Rerun web
viewer shows it, made without a display.

It serves the recording with `rerun FILE --web-viewer` on local ports, opens the viewer in headless
Chromium (Debian package `chromium`; WebGL on the SwiftShader software renderer), waits for the viewer
to load and draw, and saves a screenshot over the Chrome DevTools protocol. The protocol client is
`websockets`, which MuJoCo's `mujoco-studio` brings into the environment (it is not a declared dependency:
`pip install websockets` where it is missing).
"""

import base64
import itertools
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.parse
import urllib.request
from pathlib import Path

from pipeline.errors import PipelineError

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "chromium-headless-shell")


class ScreenshotError(PipelineError):
    """The screenshot could not be made (no Chromium, no viewer, nothing drawn)."""


def find_chromium() -> str:
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    raise ScreenshotError(f"no headless browser found ({', '.join(CHROMIUM_NAMES)}); on Debian: "
                          "`sudo apt-get install chromium`")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _wait_for_http(url: str, seconds: float) -> bytes:
    deadline = time.monotonic() + seconds
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2) as response:
                return response.read()
        except OSError:
            if time.monotonic() > deadline:
                raise ScreenshotError(f"{url} did not answer within {seconds:.0f} s") from None
            time.sleep(0.3)


def screenshot(recording: Path, out: Path, width: int = 1600, height: int = 900, settle_s: float = 25.0) -> Path:
    """Save the web viewer's view of `recording` (its default blueprint) to the PNG `out`, `settle_s` seconds
    after the page started loading."""
    try:
        from websockets.sync.client import connect  # only this tool needs it
    except ImportError:
        raise ScreenshotError("the screenshot tool needs `websockets` (pip install websockets)") from None

    recording = Path(recording)
    if not recording.is_file():
        raise ScreenshotError(f"{recording}: no such recording")
    browser = find_chromium()
    web_port, grpc_port, debug_port = _free_port(), _free_port(), _free_port()
    rerun = Path(sys.executable).with_name("rerun")
    viewer = subprocess.Popen(
        [str(rerun) if rerun.is_file() else "rerun", str(recording), "--web-viewer", "--bind", "127.0.0.1",
         "--web-viewer-port", str(web_port), "--port", str(grpc_port), "--hide-welcome-screen"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # its own process group: `rerun` is a launcher whose viewer is a child process
    chromium = None
    try:
        _wait_for_http(f"http://127.0.0.1:{web_port}/", 30)
        chromium = subprocess.Popen(
            [browser, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--no-first-run", f"--window-size={width},{height}", f"--remote-debugging-port={debug_port}",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )
        pages = json.loads(_wait_for_http(f"http://127.0.0.1:{debug_port}/json/list", 30))
        socket_url = next(page["webSocketDebuggerUrl"] for page in pages if page.get("type") == "page")
        source = urllib.parse.quote(f"rerun+http://127.0.0.1:{grpc_port}/proxy", safe="")
        page_url = f"http://127.0.0.1:{web_port}/?url={source}&renderer=webgl"
        ids = itertools.count(1)
        with connect(socket_url, max_size=None, open_timeout=30) as devtools:

            def call(method: str, **params) -> dict:
                number = next(ids)
                devtools.send(json.dumps({"id": number, "method": method, "params": params}))
                while True:
                    message = json.loads(devtools.recv(timeout=60))
                    if message.get("id") == number:
                        if "error" in message:
                            raise ScreenshotError(f"{method}: {message['error']}")
                        return message.get("result", {})

            call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)
            call("Page.navigate", url=page_url)
            time.sleep(settle_s)
            image = base64.b64decode(call("Page.captureScreenshot", format="png")["data"])
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(image)
        return out
    finally:
        for process in (chromium, viewer):
            if process is not None:
                _stop_group(process)


def _stop_group(process: subprocess.Popen) -> None:
    """Stop `process` and every process it started (its own session)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            return
        try:
            process.wait(timeout=10)
            return
        except subprocess.TimeoutExpired:
            continue
