"""The live viewer: meshcat's server in a child process, and ``virbot view`` playing on it.

:func:`serve` starts the server bound to 127.0.0.1 only, prints its URL, plays the session
live at the speed of the simulation clock once a browser is there, then leaves the recording
on the page. The child is this module run as ``python -m virbot_vr.viewer.server serve``; it
dies with its parent, so a killed `virbot view` leaves no orphan.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import io
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.errors import VirbotError
from .recorder import play
from .stage import FPS, Stage, local_bridge, visualizer

# ---------------------------------------------------------------------------- the live server

class PortTaken(VirbotError):
    pass


@dataclass
class Server:
    """meshcat's server in a child process, bound to 127.0.0.1; ``close()`` ends it."""

    proc: subprocess.Popen
    zmq_url: str
    web_url: str

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(3)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()


def start_server(port: int | None = None) -> Server:
    """Start the server (web page on ``port``, or the first free one from 7000)."""
    args = [sys.executable, "-m", "virbot_vr.viewer.server", "serve", "--parent", str(os.getpid())]
    if port is not None:
        args += ["--port", str(port)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL,
                            text=True)
    got: dict[str, str] = {}
    assert proc.stdout is not None
    while "web_url" not in got:
        line = proc.stdout.readline()
        if not line:
            break
        key, _, value = line.strip().partition("=")
        got[key] = value
    if "web_url" not in got:
        proc.wait()
        proc.stdout.close()
        if "taken" in got:
            raise PortTaken(f"port {got['taken']} on 127.0.0.1 is taken: choose another with --port")
        raise VirbotError(f"the meshcat server did not start: {got.get('error', 'no reason given')}")
    return Server(proc, got["zmq_url"], got["web_url"])


def serve(trajectory: str | Path, port: int | None = None, speed: float = 1.0,
          on_ready: Callable[[str], None] = print, wait_for_browser: bool = True) -> None:
    """``virbot view``: start the server, print the URL, play the session live (once a
    browser is there), keep the recording on the page, serve until Ctrl-C or SIGTERM."""
    server = start_server(port)
    old = signal.signal(signal.SIGTERM, _exit_on_sigterm)
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its own "open the URL"
            vis = visualizer(server.zmq_url)
        on_ready(server.web_url)
        if wait_for_browser:
            print("waiting for a browser to open the page ...", flush=True)
            _wait_for_browser(vis.window)
        stage = Stage(vis, FPS, live=True, speed=speed)
        play(stage, trajectory, on_event=lambda e: print(e.line(), flush=True))
        stage.finish(play=False)
        print("replay done: the whole session is under Animations on the page; Ctrl-C to stop", flush=True)
        while server.proc.poll() is None:
            time.sleep(0.5)
    finally:
        server.close()
        signal.signal(signal.SIGTERM, old)


def _wait_for_browser(window: Any) -> None:
    """meshcat's ``ViewerWindow.wait``, in slices of 0.2 s. The kernel may hand Ctrl-C to any
    thread not blocking it (numpy's, SAPIEN's); there it only sets Python's flag, which a
    main thread blocked in zmq never looks at, and the viewer waited on (1 run in 3)."""
    window.zmq_socket.send(b"wait")
    while not window.zmq_socket.poll(200):
        pass
    window.zmq_socket.recv()


def _exit_on_sigterm(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def _serve_child(port: int | None, parent: int) -> int:
    """The server process: meshcat's bridge, its web page bound to 127.0.0.1 only; it dies
    with its parent (PR_SET_PDEATHSIG), so a killed `virbot view` leaves no orphan."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:
        return 1
    try:
        with contextlib.redirect_stdout(sys.stderr):
            bridge = local_bridge(port)
    except OSError as e:
        print(f"taken={port}" if port is not None else f"error={e}", flush=True)
        return 2
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()
    return 0


def _main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m virbot_vr.viewer.server")
    sub = p.add_subparsers(dest="what", required=True)
    s = sub.add_parser("serve", help="(internal) the meshcat server process")
    s.add_argument("--port", type=int)
    s.add_argument("--parent", type=int, required=True)
    args = p.parse_args(argv)
    return _serve_child(args.port, args.parent)


if __name__ == "__main__":
    sys.exit(_main())
