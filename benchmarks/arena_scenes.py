"""Arena scenes: each arena imported with its layout hint (`virbot import-arena`), loaded,
built in SAPIEN (physics only) and, with --render, pictured; prints the time of each step,
the scene's size and the movements planner's path from the robot's start to every location.

Runs on the project's own arena (benchmarks/data/gpsr/arenas/Tlalpan2026, its hint in
maps/layout.toml) and, when ../shared holds them, the RoboCup 2024 and 2025 arenas with the
hints of benchmarks/data/gpsr/layouts/ (read from ../shared, never copied). Exit 1 when an
arena fails to import or a location cannot be reached.

    python benchmarks/arena_scenes.py [--seed N] [--render DIR] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from virbot_vr.body.robot import place_nodes  # noqa: E402
from virbot_vr.core.errors import VirbotError  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.house.arena_scene import import_arena_scene  # noqa: E402
from virbot_vr.house.loader import load_scene  # noqa: E402
from virbot_vr.house.sim import Sim  # noqa: E402
from virbot_vr.mind.planner import MovementsPlanner  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

SHARED = HERE.parent.parent / "shared" / "benchmarks" / "gpsr" / "arenas"
OWN = HERE / "data" / "gpsr" / "arenas"
LAYOUTS = HERE / "data" / "gpsr" / "layouts"


def arenas() -> dict[str, tuple[Path, Path | None]]:
    """Arena name -> (its folder, its layout hint when kept apart from it)."""
    out: dict[str, tuple[Path, Path | None]] = {}
    if SHARED.is_dir():
        for folder in sorted(p for p in SHARED.iterdir() if p.is_dir()):
            hint = LAYOUTS / f"{folder.name}.toml"
            out[folder.name] = (folder, hint if hint.is_file() else None)
    else:
        print(f"# no {SHARED}: the competition arenas are left out")
    for folder in sorted(p for p in OWN.iterdir() if p.is_dir()):
        out[folder.name] = (folder, None)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="arena_scenes", description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=0, help="where the objects are put")
    ap.add_argument("--render", type=Path, metavar="DIR", help="also write a top view of each arena here")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the figures into this PNG")
    args = ap.parse_args(argv)
    status = 0
    groups: list[FigureGroup] = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, (folder, hint) in arenas().items():
            out = Path(tmp) / name
            try:
                t0 = time.perf_counter()
                done = import_arena_scene(folder, out, hint, args.seed)
                t1 = time.perf_counter()
                scene = load_scene(out)
                t2 = time.perf_counter()
                sim = Sim(scene, visual=False)
                for _ in range(90):
                    sim.idle(1 / 90)
                t3 = time.perf_counter()
            except VirbotError as e:
                print(f"{name}: {e}")
                status = 1
                continue
            print(f"{name}: {len(scene.rooms)} rooms, {len(scene.furniture)} furniture, "
                  f"{sum(p.mark for p in scene.places.values())} marks, {len(scene.objects)} objects, "
                  f"{len(scene.walls)} walls, {len(scene.places)} places, {len(scene.edges)} edges; "
                  f"import {1000 * (t1 - t0):.0f} ms, load {1000 * (t2 - t1):.0f} ms, "
                  f"SAPIEN build + 1 s of physics {1000 * (t3 - t2):.0f} ms"
                  + ("" if done.layout else " (no layout hint)"))
            groups.append(FigureGroup(f"{name}: {len(scene.rooms)} rooms, {len(scene.places)} places, "
                                      f"{len(scene.objects)} objects", [
                Bar("import", 1000 * (t1 - t0), " ms", text=f"{1000 * (t1 - t0):.0f} ms"),
                Bar("load", 1000 * (t2 - t1), " ms", text=f"{1000 * (t2 - t1):.0f} ms"),
                Bar("SAPIEN build, 1 s physics", 1000 * (t3 - t2), " ms", text=f"{1000 * (t3 - t2):.0f} ms")],
                log=True))
            planner, nodes, start = MovementsPlanner(scene.graph), place_nodes(scene), scene.start["robot"].at
            lengths = []
            for w in done.arena.locations:
                path = planner.best_global_path(start, nodes[w.name])
                if path is None:
                    print(f"  no path from {start} to {w.name}")
                    status = 1
                    continue
                metres = sum(math.dist(scene.places[a].xy, scene.places[b].xy) for a, b in zip(path, path[1:]))
                lengths.append((metres, len(path) - 1, w.name))
            paths: list[Bar] = []
            if lengths:
                lengths.sort()
                mean = sum(m for m, _, _ in lengths) / len(lengths)
                paths = [Bar("mean", mean, " m", text=f"{mean:.1f} m"),
                         Bar(f"shortest ({lengths[0][2]})", lengths[0][0], " m", text=f"{lengths[0][0]:.1f} m"),
                         Bar(f"longest ({lengths[-1][2]})", lengths[-1][0], " m", text=f"{lengths[-1][0]:.1f} m")]
                print(f"  paths from the robot's start ({start}) to the {len(lengths)} locations: mean {mean:.1f} m, "
                      f"shortest {lengths[0][0]:.1f} m ({lengths[0][2]}), longest {lengths[-1][0]:.1f} m "
                      f"({lengths[-1][2]}, {lengths[-1][1]} legs)")
            unreached = len(done.arena.locations) - len(lengths)
            groups.append(FigureGroup(f"paths from {start} to the {len(lengths)} locations"
                                      + (f" ({unreached} unreached)" if unreached else ""), paths))
            if args.render:
                from virbot_vr.app.house import House

                args.render.mkdir(parents=True, exist_ok=True)
                t4 = time.perf_counter()
                House(str(out), visual=True).snapshot(args.render / f"{name}.png", camera="house")
                print(f"  snapshot {args.render / f'{name}.png'}: {time.perf_counter() - t4:.1f} s (640x480, "
                      "build included)")
    if args.plot:
        drawn = figures("arena scenes: imported, loaded, built; the robot's paths", groups, args.plot, columns=2,
                        subtitle=f"objects put with seed {args.seed}")
        print(f"plot: {drawn}")
    return status


if __name__ == "__main__":
    sys.exit(main())
