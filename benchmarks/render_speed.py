"""Off-screen rendering through SAPIEN (lavapipe on the CPU here): one snapshot from each
named camera at 640x480 with the default shader, saved as PNGs, and the steady time per
frame (goal: < 100 ms). The house is shown 9 s into put-that-there (the mother pointing at
the coffee table).

    .venv/bin/python benchmarks/render_speed.py [--out DIR] [--frames 20] [--shader trivial] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from virbot_vr.app.house import House  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.core.images import save_png  # noqa: E402
from virbot_vr.house.sim import render_unavailable  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

GOAL_MS = 100.0


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=Path(tempfile.gettempdir()) / "virbot-snapshots",
                    help="where the PNGs go (default: a folder in the system's temporary directory)")
    ap.add_argument("--frames", type=int, default=20, help="frames timed per camera")
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--shader", default="default", help="default (lit, shadows) or trivial (unlit)")
    ap.add_argument("--trajectory", default="put-that-there")
    ap.add_argument("--at", type=float, default=9.0)
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table's figures into this PNG")
    args = ap.parse_args(argv)
    reason = render_unavailable()
    if reason:
        print(f"render speed: cannot render here: {reason}")
        return 1
    w, h = (int(v) for v in args.size.split("x"))
    house = House(visual=True, shader=args.shader)
    sim = house.sim
    house.perceive(args.trajectory, until=args.at)
    print(f"render speed, {args.shader} shader, {w}x{h}, {args.trajectory} at {args.at:.1f} s")
    print(f"{'camera':<9} {'first frame':>12} {'steady ms/frame':>16}  file")
    worst = 0.0
    firsts: list[Bar] = []
    steadies: list[Bar] = []
    for cam in sim.scene.cameras:
        t0 = time.perf_counter()
        img = sim.render(cam, w, h)
        first = time.perf_counter() - t0
        t0 = time.perf_counter()
        for _ in range(args.frames):
            sim.render(cam, w, h)
        steady = (time.perf_counter() - t0) / args.frames * 1000
        worst = max(worst, steady)
        path = args.out / f"{cam}-{w}x{h}.png"
        save_png(img, path)
        print(f"{cam:<9} {first * 1000:>10.0f} ms {steady:>13.1f} ms  {path}")
        firsts.append(Bar(cam, first * 1000, " ms", text=f"{first * 1000:.0f} ms"))
        steadies.append(Bar(cam, steady, " ms", GOAL_MS, True, ok=steady < GOAL_MS, text=f"{steady:.1f} ms"))
    print(f"steady rendering: worst {worst:.1f} ms/frame (goal < {GOAL_MS:.0f} ms: "
          f"{'met' if worst < GOAL_MS else 'missed'})")
    if args.plot:
        groups = [FigureGroup("steady ms per frame", steadies),
                  FigureGroup("first frame (the scene set up), ms", firsts, log=True)]
        drawn = figures(f"render speed, {args.shader} shader, {w}x{h}", groups, args.plot, columns=2,
                        subtitle=f"{args.trajectory} at {args.at:.1f} s; {args.frames} frames timed per camera")
        print(f"plot: {drawn}")
    return 0 if worst < GOAL_MS else 1


if __name__ == "__main__":
    sys.exit(main())
