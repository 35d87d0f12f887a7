"""GPSR tasks carried out (issue 14): generated commands, each from its own episode in an arena,
carried out by the robot and scored against the simulation (virbot_vr/trial, `virbot gpsr`).

Two draws per arena: **dev** (seed 1), the one whose failures are read and built against,
and **test** (seed 7919), never read episode by episode: only its tables are printed. The
goals, per arena and draw: >= 85% of commands carried out, every command kind >= 70%, and
100 episodes within 10 minutes. Exit 1 when one is missed.

Runs on the project's own arena (Tlalpan2026) and, when ../shared holds them, the RoboCup 2024
and 2025 arenas with the hints of benchmarks/data/gpsr/layouts/.

    python benchmarks/gpsr_tasks.py [-n 100] [--arena NAME] [--dev-only] [--show] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from arena_scenes import arenas  # noqa: E402

from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.trial.run import Trial, run  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

DRAWS = {"dev": 1, "test": 7919}
"""Draw -> the seed of its commands (episode i is laid out with seed + i)."""
GOAL_ALL, GOAL_KIND, GOAL_S_PER_100 = 0.85, 0.70, 600.0


def per_100(trial: Trial) -> float:
    """Wall seconds per 100 episodes."""
    return sum(e.wall_s for e in trial.episodes) * 100 / max(1, len(trial.episodes))


def bars(trial: Trial) -> list[Bar]:
    """The trial's table as bars: each kind's share carried out, then the whole run's."""
    out = []
    for kind, c in trial.by_kind().items():
        n = sum(c.values())
        out.append(Bar(f"{kind} ({n})", 100 * c["carried out"] / n, "%", 100 * GOAL_KIND,
                       text=f"{c['carried out']}/{n} {100 * c['carried out'] / n:.0f}%"))
    n = len(trial.episodes)
    done = sum(e.score.outcome == "carried out" for e in trial.episodes)
    out.append(Bar(f"all ({n})", 100 * trial.carried_out, "%", 100 * GOAL_ALL,
                   text=f"{done}/{n} {100 * trial.carried_out:.0f}%"))
    return out


def missed(trial: Trial) -> list[str]:
    out = []
    if trial.carried_out < GOAL_ALL:
        out.append(f"{100 * trial.carried_out:.0f}% carried out (goal {100 * GOAL_ALL:.0f}%)")
    for kind, c in trial.by_kind().items():
        share = c["carried out"] / sum(c.values())
        if share < GOAL_KIND:
            out.append(f"{kind} {100 * share:.0f}% (goal {100 * GOAL_KIND:.0f}%)")
    wall = per_100(trial)
    if wall > GOAL_S_PER_100:
        out.append(f"{wall:.0f} s per 100 episodes (goal {GOAL_S_PER_100:.0f} s)")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="gpsr_tasks", description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=100, help="commands per arena and draw (default: 100)")
    ap.add_argument("--arena", help="only this arena (a name of the table)")
    ap.add_argument("--dev-only", action="store_true", help="leave the test draw out")
    ap.add_argument("--show", action="store_true", help="print each dev episode not carried out")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the tables' figures into this PNG")
    args = ap.parse_args(argv)
    status = 0
    groups: list[FigureGroup] = []
    walls: list[Bar] = []
    draws = {"dev": DRAWS["dev"]} if args.dev_only else DRAWS
    with tempfile.TemporaryDirectory(prefix="gpsr-tasks-") as tmp:
        for name, (folder, hint) in arenas().items():
            if args.arena and name != args.arena:
                continue
            for draw, seed in draws.items():
                trial = run(folder, Path(tmp) / name / draw, layout=hint, seed=seed, count=args.n)
                print(f"\n## {name}, {draw} (seed {seed})")
                if draw == "dev" and args.show:
                    for e in trial.episodes:
                        if e.score.outcome != "carried out":
                            print("\n".join(e.lines()))
                print("\n".join(trial.table()))
                if draw == "dev":
                    print("\n".join(trial.reasons()))
                print(trial.set_up_line())
                print(trial.times())
                misses = missed(trial)
                print(f"goals: {'MISSED: ' + '; '.join(misses) if misses else 'met'}")
                status = max(status, 1 if misses else 0)
                groups.append(FigureGroup(f"{name}, {draw} (seed {seed}): carried out", bars(trial)))
                walls.append(Bar(f"{name}, {draw}", per_100(trial), " s", GOAL_S_PER_100, at_most=True,
                                 text=f"{per_100(trial):.0f} s"))
    if args.plot:
        groups.append(FigureGroup("wall seconds per 100 episodes", walls))
        drawn = figures("GPSR tasks carried out, per arena and draw", groups, args.plot, columns=len(draws),
                        subtitle=f"{args.n} commands per arena and draw")
        print(f"plot: {drawn}")
    return status


if __name__ == "__main__":
    sys.exit(main())
