"""The rule engine behind its sandbox and watchdog: what the process boundary costs a plan,
and how fast a hostile rule file is stopped in the real command.

1. One request to the engine process (a pipe round trip, pickled), and the requests a plan
   makes, side by side with the plan's own time in the same run: the share of planning spent
   crossing the boundary.
2. Each rule file of ``benchmarks/data/hostile-rules/`` added to a copy of the project's data,
   then ``virbot replay breakfast-mother --events FILE`` run: goal, an exit within 5 s with
   status 2, one line on stderr, and every event written before it still valid JSON.

Exits 1 when a goal is missed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from virbot_vr.core.cd import parse
from virbot_vr.core.files import data_path, png_path
from virbot_vr.mind.rulebase import RuleBase
from virbot_vr.viewer.plots import Bar, FigureGroup, figures, short_cd

HOSTILE = Path(__file__).parent / "data" / "hostile-rules"
GOAL_SECONDS = 5.0
"""The issue's bound for a hostile file to end the command."""
GOAL_SHARE = 0.25
"""The boundary may cost at most this share of a kitchen plan."""


def round_trip_us(n: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "one.clp"
        path.write_text("(deftemplate a (slot x))\n")
        rb = RuleBase([path])
        rb.facts("a")
        t0 = time.perf_counter()
        for _ in range(n):
            rb.facts("a")
        return (time.perf_counter() - t0) / n * 1e6


def plan_costs(repeat: int) -> list[tuple[str, float, float]]:
    """(goal, median ms, requests per plan) for the paper's two goals in the kitchen."""
    sys.path.insert(0, str(Path(__file__).parent))
    from planning import PAPER, kitchen, time_goal

    planner, body = kitchen()
    rows = []
    for text in PAPER:
        goal = parse(text)
        before = planner.rules._engine.sent
        times = [time_goal(planner, body, goal)[0] * 1000 for _ in range(repeat)]
        rows.append((text, statistics.median(times), (planner.rules._engine.sent - before) / repeat))
    return rows


def hostile_run(rule_file: Path, work: Path) -> tuple[float, int, str, int, bool]:
    """(seconds, exit status, last stderr line, events kept, all events valid JSON)."""
    home = work / rule_file.stem
    for folder in ("scenes", "fusion", "rules", "scripts_cd"):
        shutil.copytree(data_path(folder), home / folder)
    shutil.copy(rule_file, home / "rules" / f"zz-{rule_file.name}")  # loads after planner.clp
    events = home / "events.jsonl"
    virbot = Path(sys.executable).parent / "virbot"
    t0 = time.perf_counter()
    run = subprocess.run([str(virbot), "replay", "breakfast-mother", "--events", str(events)], capture_output=True,
                         text=True, env={**os.environ, "VIRBOT_HOME": str(home)}, timeout=120)
    seconds = time.perf_counter() - t0
    lines = events.read_text().splitlines() if events.exists() else []
    valid = True
    for line in lines:
        try:
            json.loads(line)
        except ValueError:
            valid = False
    err = run.stderr.strip().splitlines()
    return seconds, run.returncode, err[-1] if err else "", len(lines), valid and "Traceback" not in run.stderr


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=30, help="timed plans per goal")
    ap.add_argument("--round-trips", type=int, default=2000, help="requests timed for the round trip")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the figures into this PNG")
    args = ap.parse_args(argv)
    missed = 0
    shares: list[Bar] = []
    hostile: list[Bar] = []
    rt = round_trip_us(args.round_trips)
    print(f"rule engine: one request to the engine process {rt:.0f} us (mean of {args.round_trips})")
    for text, ms, requests in plan_costs(args.repeat):
        share = requests * rt / 1000 / ms
        ok = share <= GOAL_SHARE
        missed += not ok
        shares.append(Bar(f"{short_cd(parse(text))} ({ms:.2f} ms, {requests:.1f} requests)", 100 * share, "%",
                          100 * GOAL_SHARE, at_most=True, text=f"{share:.0%}"))
        print(f"  kitchen plan {text[:58]:60} {ms:6.2f} ms, {requests:4.1f} requests = {share:4.0%} of it "
              f"(goal <= {GOAL_SHARE:.0%}: {'met' if ok else 'MISSED'})")
    print(f"hostile rule files in `virbot replay` (goal: exit 2 within {GOAL_SECONDS:g} s, one line, events kept)")
    with tempfile.TemporaryDirectory() as tmp:
        for rule_file in sorted(HOSTILE.glob("*.clp")):
            seconds, code, last, kept, valid = hostile_run(rule_file, Path(tmp))
            ok = seconds < GOAL_SECONDS and code == 2 and rule_file.name in last and valid
            missed += not ok
            hostile.append(Bar(f"{rule_file.name} (exit {code}, {kept} events)", seconds, " s", GOAL_SECONDS,
                               at_most=True, ok=ok, text=f"{seconds:.2f} s" + ("" if ok else " MISSED")))
            print(f"  {rule_file.name:26} {seconds:5.2f} s  exit {code}  {kept:3} events kept  "
                  f"{'met' if ok else 'MISSED'}  | {last[:110]}")
    if args.plot:
        groups = [FigureGroup("the boundary's share of a kitchen plan", shares),
                  FigureGroup("hostile rule files in `virbot replay`: seconds to exit 2, one line, events kept",
                              hostile)]
        drawn = figures("the rule engine behind its sandbox and watchdog", groups, args.plot,
                        subtitle=f"one request to the engine process: {rt:.0f} us (mean of {args.round_trips})")
        print(f"plot: {drawn}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
