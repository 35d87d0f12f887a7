"""`--ray auto` on a cluster that `ray start` made, as a lab runs the speech sweep (README,
"Batch evaluation"): the same tables as one process. The cluster is this test's own: a free
port, its own temp folder, listening on 127.0.0.1 only (Ray's one-machine switch, for the
head and the driver alike), stopped with its process group; a cluster of the user's, if one
runs, is never touched (no `ray stop`)."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BIN = Path(sys.executable).parent
SPEECH = ["eval", "speech", "--commands", "2", "--snr", "5", "--nbest", "2", "--no-plot"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _tables(out: str) -> str:
    """The figures, without the lines that say how it ran and how long it took."""
    return re.sub(r"(?m)^(speech benchmark|decoding alone)\b.*$", "", out)


def test_the_speech_benchmark_on_a_cluster_ray_start_made() -> None:
    port = _free_port()
    env = {**os.environ, "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_USAGE_STATS_ENABLED": "0"}
    with tempfile.TemporaryDirectory(prefix="ray", dir="/tmp") as temp:  # short: Ray's sockets live there
        head = subprocess.Popen([BIN / "ray", "start", "--head", "--block", "--port", str(port), "--num-cpus", "2",
                                 "--include-dashboard", "false", "--disable-usage-stats", f"--temp-dir={temp}"],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            env["RAY_ADDRESS"] = f"127.0.0.1:{port}"  # what "auto" joins, as after `ray start` on this machine
            deadline = time.monotonic() + 60
            while subprocess.run([BIN / "ray", "status"], env=env, capture_output=True).returncode != 0:
                assert time.monotonic() < deadline, "the Ray head did not come up in 60 s"
                time.sleep(0.5)
            on_cluster = subprocess.run([BIN / "virbot", *SPEECH, "--ray", "auto"], env=env, capture_output=True,
                                        text=True, timeout=300)
        finally:
            os.killpg(head.pid, signal.SIGTERM)  # `ray start --block` stops the cluster it started
            head.wait(60)
    assert on_cluster.returncode == 0, on_cluster.stderr[-2000:]
    assert "(one Ray task per CPU)" in on_cluster.stdout
    alone = subprocess.run([BIN / "virbot", *SPEECH, "--workers", "1"], capture_output=True, text=True, timeout=300)
    assert alone.returncode == 0
    assert _tables(on_cluster.stdout) == _tables(alone.stdout) and "(a)lit" in alone.stdout
