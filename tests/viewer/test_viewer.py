"""The meshcat viewer in a real browser: Debian's headless Chromium driven by Playwright
(never Playwright's own browser download), SwiftShader WebGL, no mocks.

The static page of a short replay and the live server's page both draw a scene that is not
blank and log no errors; the live server binds 127.0.0.1 only, says so in one line when its
port is taken, and leaves no server process behind after SIGTERM or Ctrl-C.
"""

from __future__ import annotations

import ctypes
import io
import os
import selectors
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from virbot_vr.body.face import expression_after
from virbot_vr.cli import main
from virbot_vr.core.cd import CD, Quote
from virbot_vr.core.events import Event
from virbot_vr.house.loader import load_scene
from virbot_vr.viewer.recorder import play
from virbot_vr.viewer.stage import Stage, _PageWindow

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
SHORT = "put-that-there"
"""11.7 s of user, then the robot (about 50 s: it looks before it fetches what it has not seen):
pointing, a ray, a planned path, a carried object."""

# No skips: the set-up installs Debian's chromium and playwright; a missing one is a failure.
from playwright.sync_api import sync_playwright  # noqa: E402


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory):
    """One headless Chromium (a fresh profile) for the module."""
    assert Path(CHROMIUM).exists(), "Debian's chromium is missing: run bash tools/bootstrap.sh test as root"
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM, headless=True,
            args=FLAGS, viewport={"width": 800, "height": 600})
        yield ctx
        ctx.close()


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Stage, Path]:
    """The short replay recorded as a static page."""
    import meshcat

    vis_window = _PageWindow()
    stage = Stage(meshcat.Visualizer(window=vis_window))
    play(stage, SHORT)
    stage.finish(play=True)
    page = tmp_path_factory.mktemp("viewer") / "short.html"
    page.write_text(vis_window.get_scene(), encoding="utf-8")
    return stage, page


class _Watch:
    """What a page logged: console errors (favicon 404s aside), page errors, requests."""

    def __init__(self, page) -> None:
        self.errors: list[str] = []
        self.requests: list[str] = []
        page.on("console", self._console)
        page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))
        page.on("request", lambda r: self.requests.append(r.url))
        page.on("requestfailed", lambda r: self.errors.append(f"failed: {r.url}"))
        page.on("response", lambda r: r.status >= 400 and not r.url.endswith("/favicon.ico")
                and self.errors.append(f"{r.status}: {r.url}"))

    def _console(self, m) -> None:
        if m.type == "error" and not ("404" in m.text and "Failed to load resource" in m.text):
            self.errors.append(f"console: {m.text}")


def _not_blank(png: bytes) -> None:
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)
    assert img.std() > 20, f"the screenshot is nearly uniform (std {img.std():.1f})"
    colours = len(np.unique((img // 16).reshape(-1, 3), axis=0))
    assert colours > 40, f"only {colours} colours: no scene drawn"


# ------------------------------------------------------------------------------ pure parts

def test_face_follows_the_event_stream() -> None:
    said = Event(1.0, "speech", None, '"robot bring the milk" 0.8', {"nbest": [["robot bring the milk", 0.8]]})
    goal = Event(1.0, "fusion", CD.of("ATRANS", actor="robot", object="milk", to="mother"), "", {"goal": True})
    planned = Event(1.0, "planner", CD.of("ATRANS", actor="robot", object="milk", to="mother"), "goal")
    again = Event(1.0, "language", CD.of("SPEAK", actor="robot", object=Quote("Could you repeat that, please?"),
                                         to="mother"))
    which = Event(1.0, "fusion", CD.of("SPEAK", actor="robot", object=Quote("Which one do you mean?"), to="mother"),
                  "asks: the gestures do not settle it")
    done = Event(1.0, "say", CD.of("SPEAK", actor="robot", object=Quote("Here is the bread.")), "Here is the bread.")
    assert [expression_after(e) for e in (said, goal, planned, again, which, done)] == \
        ["attentive", "content", "content", "puzzled", "puzzled", None]


def test_recording_moves_what_moves(recorded: tuple[Stage, Path]) -> None:
    stage, page = recorded
    clips = {p.lower(): c for p, c in stage.anim.clips.items()}
    keys = lambda path, prop: len(clips[path].tracks[prop].frames) if path in clips else 0  # noqa: E731
    assert keys("/meshcat/user/head", "position") > 20
    assert keys("/meshcat/robot", "position") > 20
    assert keys("/meshcat/objects/newspaper", "position") > 5, "the robot carries the newspaper"
    assert keys("/meshcat/overlays/ray/1", "visible") >= 2, "the pointing ray shows, then goes"
    assert keys("/meshcat/overlays/held", "visible") >= 2, "the held object is marked"
    assert any(p.startswith("/meshcat/overlays/path/") for p in clips), "the planned path is drawn"
    assert keys("/meshcat/robot/face/attentive", "visible") >= 2
    assert keys("/meshcat/robot/face/content", "visible") >= 2
    assert sum(p.startswith("/Cameras/default/rotated/<object>/hud/caption-") for p in clips) > 5
    assert page.stat().st_size < 20e6
    assert b"<script src=" not in page.read_bytes()


# ------------------------------------------------------------------------------ in a browser

def test_static_page_draws_the_house(browser, recorded: tuple[Stage, Path]) -> None:
    stage, path = recorded
    page = browser.new_page()
    watch = _Watch(page)
    page.goto(path.as_uri())
    page.wait_for_selector("canvas")
    page.wait_for_function("window.virbotDrawn !== undefined", timeout=15000)
    assert page.evaluate("window.virbotDrawn") < 5000, "the page takes too long to draw"
    duration = page.evaluate("viewer.animator.duration")
    recorded_s = stage.frame / stage.fps
    assert recorded_s > 30 and abs(duration - recorded_s) < 0.5, \
        f"the timeline is {duration} s long, the recording {recorded_s:.1f} s"  # the page plays all of it
    page.evaluate("viewer.animator.pause(); viewer.animator.seek(9.5)")  # pointing at the coffee table
    page.wait_for_timeout(400)
    _not_blank(page.screenshot())
    assert page.evaluate('viewer.scene_tree.find(["meshcat", "overlays", "ray", "1"]).object.visible')
    # played to its end, the page keeps the last frame: the newspaper on the coffee table
    page.evaluate("viewer.animator.reset(); viewer.animator.mixer.timeScale = 200; viewer.animator.play()")
    page.wait_for_function("!viewer.animator.playing", timeout=10000)
    at = page.evaluate('viewer.scene_tree.find(["meshcat", "objects", "newspaper"]).object.position.toArray()')
    table = load_scene().boxes["coffee-table"]
    assert table.holds_xy(at) and at[2] > table.hi[2] - 0.05, f"the newspaper ended at {at}"
    assert not watch.errors, watch.errors
    assert watch.requests == [path.as_uri()], f"the page is not self-contained: {watch.requests}"
    page.close()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _die_with_pytest() -> None:
    """In the child: SIGTERM when the test process dies (a killed test run leaves no viewer)."""
    ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def _as_a_background_job() -> None:
    """In the child: SIGINT ignored, as a non-interactive shell starts `cmd &` (and what it
    runs inherits): how the test suite ran when this test hung."""
    _die_with_pytest()
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _start_view(port: int, background: bool = False) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen([sys.executable, "-c", "from virbot_vr.cli import entry; entry()",
                             "view", "--trajectory", SHORT, "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_as_a_background_job if background else _die_with_pytest)
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if sel.select(timeout=0.5):
            line = proc.stdout.readline()
            if line.startswith("open "):
                return proc, line.split()[1]
            if not line:
                break
    proc.kill()
    raise AssertionError(f"virbot view did not print its URL: {proc.stderr.read()}")


def _children(pid: int) -> list[int]:
    text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    return [int(c) for c in text.split()]


def _gone(pid: int, within: float = 5.0) -> bool:
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        stat = Path(f"/proc/{pid}/stat").read_text().split(") ")[-1]
        if stat.startswith("Z"):  # a zombie waiting for its reaper has stopped serving
            return True
        time.sleep(0.1)
    return False


def _listening(port: int) -> list[str]:
    """Local addresses listening on ``port`` (from /proc/net/tcp and tcp6)."""
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for row in Path(table).read_text().splitlines()[1:]:
            local, state = row.split()[1], row.split()[3]
            addr, _, p = local.rpartition(":")
            if state == "0A" and int(p, 16) == port:
                found.append(addr)
    return found


def test_live_page_then_sigterm_leaves_no_server(browser) -> None:
    port = _free_port()
    proc, url = _start_view(port)
    try:
        assert url == f"http://127.0.0.1:{port}/static/"
        assert _listening(port) == ["0100007F"], "the web page must listen on 127.0.0.1 only"
        servers = _children(proc.pid)
        assert len(servers) == 1
        page = browser.new_page()
        watch = _Watch(page)
        page.goto(url)
        page.wait_for_selector("canvas")
        page.wait_for_function('viewer.scene_tree.find(["meshcat", "robot", "body", "<object>"]).object.type'
                               ' === "Mesh"', timeout=15000)
        page.wait_for_timeout(1500)  # the replay has begun: the browser is there
        _not_blank(page.screenshot())
        page.close()
        assert not watch.errors, watch.errors
    finally:
        proc.send_signal(signal.SIGTERM)
        rc = proc.wait(10)
    assert rc == 128 + signal.SIGTERM
    assert _gone(servers[0]), "the meshcat server outlived `virbot view`"
    assert _listening(port) == []


@pytest.mark.parametrize("background", [False, True], ids=["foreground", "sigint-inherited-ignored"])
def test_ctrl_c_leaves_no_server(background: bool) -> None:
    """Ctrl-C stops the viewer in one line, also when it was started with SIGINT ignored: Python
    then leaves it ignored, and the viewer waited for a browser for ever (the suite run as a
    script's background job hung here)."""
    proc, _ = _start_view(_free_port(), background)
    servers = _children(proc.pid)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(10) == 130
    assert proc.stderr.read() == "virbot: interrupted\n"
    assert _gone(servers[0])


def test_killed_view_takes_its_server_along() -> None:
    """Even SIGKILL, which no handler sees: the server asked the kernel to end it with its parent."""
    proc, _ = _start_view(_free_port())
    servers = _children(proc.pid)
    proc.kill()
    proc.wait(10)
    assert _gone(servers[0])


def test_port_taken_says_so_in_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert main(["view", "--trajectory", SHORT, "--port", str(port)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"port {port}" in err[0] and "taken" in err[0], err
