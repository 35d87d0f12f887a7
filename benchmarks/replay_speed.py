"""Replay speed without rendering: the bundled 90 Hz trajectories replayed physics-only
(reading and checking the file, PhysX stepping, perception), on one core. Prints frames per
second and the ratio to real time (goal: >= 100x).

    .venv/bin/python benchmarks/replay_speed.py [--repeat 3] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from virbot_vr.app.house import House  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

TRAJECTORIES = ("breakfast-mother", "newspaper-father", "put-that-there")
GOAL = 100.0


def measure(house: House, name: str, repeat: int) -> tuple[int, float, float]:
    """(frames, trajectory seconds, best wall seconds) of replaying one trajectory."""
    best = float("inf")
    frames, duration = 0, 0.0
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = house.perceive(name)
        best = min(best, time.perf_counter() - t0)
        frames, duration = result.frames, result.duration
    return frames, duration, best


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="replays of each; the fastest counts")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table's figures into this PNG")
    args = ap.parse_args(argv)
    if not hasattr(os, "sched_setaffinity"):
        return _run(args.repeat, args.plot)
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {sorted(cores)[-1]})  # one core
    try:
        return _run(args.repeat, args.plot)
    finally:
        os.sched_setaffinity(0, cores)


def _run(repeat: int, plot: Path | None = None) -> int:
    t0 = time.perf_counter()
    house = House()
    house.sim  # noqa: B018  built here, outside the timed replays
    print(f"replay speed, physics only, one core (scene built once in {time.perf_counter() - t0:.2f} s)")
    print(f"{'trajectory':<18} {'frames':>7} {'seconds':>8} {'frames/s':>9} {'x real time':>12}")
    total_frames, total_time, total_wall = 0, 0.0, 0.0
    speed, rate = [], []
    for name in TRAJECTORIES:
        frames, duration, wall = measure(house, name, repeat)
        total_frames, total_time, total_wall = total_frames + frames, total_time + duration, total_wall + wall
        print(f"{name:<18} {frames:>7} {duration:>8.1f} {frames / wall:>9.0f} {duration / wall:>11.0f}x")
        speed.append(Bar(name, duration / wall, "x", text=f"{duration / wall:.0f}x"))
        rate.append(Bar(name, frames / wall, " frames/s", text=f"{frames / wall:.0f} frames/s"))
    ratio = total_time / total_wall
    print(f"{'all':<18} {total_frames:>7} {total_time:>8.1f} {total_frames / total_wall:>9.0f} {ratio:>11.0f}x"
          f"  (goal >= {GOAL:.0f}x: {'met' if ratio >= GOAL else 'missed'})")
    if plot:
        speed.append(Bar("all", ratio, "x", GOAL, text=f"{ratio:.0f}x"))
        all_rate = total_frames / total_wall
        rate.append(Bar("all", all_rate, " frames/s", text=f"{all_rate:.0f} frames/s"))
        groups = [FigureGroup("times real time", speed, unit="x real time"), FigureGroup("frames per second", rate)]
        print(f"plot: {figures('replay speed, physics only, one core', groups, plot, columns=2)}")
    return 0 if ratio >= GOAL else 1


if __name__ == "__main__":
    sys.exit(main())
