"""A long session: 10,000 commands in one session, memory and cost per command flat.

One :class:`~virbot_vr.app.session.Session` in the kitchen (real language, CLIPS fusion,
Schank scripts, planner and SAPIEN robot), the mother speaking. A cycle of 12 commands goes
round and round, one each ``--gap`` seconds of simulated time: fetch and go commands, "put the
newspaper over there" and "bring me that" with a pointing gesture just before the words, "robot
bring it" (filled from what was said before), questions, a script step ("the food is ready")
and an N-best pair the context decides. Between two commands the robot acts in ``--frames``
frames (it works while she talks, so its queue fills, merges repeats and refuses the rest).

Printed: the memory of the process and its children (RSS, the rule engine's process included)
and the median cost per command over the 100 commands before 100, half the run and the end:
the command's own work (understanding, fusion, scripts, the goal queue) and its share of the
robot's frames. Exit 1 when, from the first point to the last, memory grows by more than
``--max-growth-mb`` or the median command costs more than ``--max-slowdown`` times as much
(plus 0.5 ms for timer noise): the goals of a flat session.

    .venv/bin/python benchmarks/long_session.py [--commands 10000] [--gap 1.0] [--frames 4] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import gc
import os
import statistics
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from virbot_vr.app.house import House
from virbot_vr.core.cd import CD
from virbot_vr.core.events import Event
from virbot_vr.core.files import png_path
from virbot_vr.house.perception import POINTING_OBJECT
from virbot_vr.viewer.plots import Bar, FigureGroup, figures

SPEAKER = "mother"
CYCLE: tuple[tuple[tuple[str, ...], str | None], ...] = (
    (("robot bring the milk",), None),
    (("robot go to the kitchen",), None),
    (("put the newspaper over there",), "coffee-table"),
    (("robot bring it",), None),
    (("where is the milk",), None),
    (("robot bring the bread",), None),
    (("who has the bread",), None),
    (("the food is ready",), None),
    (("robot go to the living room",), None),
    (("bring me that",), "cup"),
    (("robot come to the dining room",), None),
    (("robot bring the mail", "robot bring the milk"), None),
)
"""(N-best list, what she points at just before saying it)."""
WINDOW = 100
"""Commands each median is taken over, ending at each reported point."""
SOURCES = ("speech", "perception", "language", "fusion", "script", "answer", "planner", "robot", "say", "world")
"""The event sources counted in the total."""


def rss_mb(pid: int | None = None, children: bool = True) -> float:
    """Resident memory of a process (and of all its descendants), MB, from /proc."""
    pid = os.getpid() if pid is None else pid
    total = 0.0
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                total += int(line.split()[1]) / 1024
        for task in Path(f"/proc/{pid}/task").iterdir() if children else ():
            for child in (task / "children").read_text().split():
                total += rss_mb(int(child))
    except (FileNotFoundError, ProcessLookupError):
        pass  # a child that ended meanwhile
    return total


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--commands", type=int, default=10_000, help="commands in the session")
    ap.add_argument("--gap", type=float, default=1.0, help="simulated seconds from one command to the next")
    ap.add_argument("--frames", type=int, default=4, help="robot frames between two commands (0: no robot)")
    ap.add_argument("--max-growth-mb", type=float, default=30.0, help="memory growth allowed, first point to last")
    ap.add_argument("--max-slowdown", type=float, default=1.5, help="cost per command allowed, last over first")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table's figures into this PNG")
    args = ap.parse_args(argv)
    n = args.commands
    points = sorted({min(WINDOW, n), max(n // 2, 1), n})

    counts: Counter[str] = Counter()

    def on_event(e: Event) -> None:
        counts[e.source] += 1
        if e.source == "say" and "refused" in e.data:
            counts["refused"] += 1
        elif e.source == "planner" and (e.text == "goal" or e.text.startswith("goal ")):
            counts[e.text.split(":")[0]] += 1

    live = House().session(SPEAKER, on_event=on_event, keep_events=False)
    dt = args.gap / max(args.frames, 1)
    own: list[float] = []
    total: list[float] = []
    rows: list[tuple[int, float, float, float, float, int, int]] = []
    wall = time.perf_counter()
    t = 0.0
    for i in range(n):
        nbest, pointed = CYCLE[i % len(CYCLE)]
        t0 = time.perf_counter()
        if pointed:
            gesture = CD.of("ATTEND", actor=SPEAKER, object=POINTING_OBJECT, to=pointed)
            live.heard(Event(t + 0.3, "perception", gesture))
        said = " | ".join(f'"{h}" 1.00' for h in nbest)
        live.heard(Event(t + 0.5, "speech", None, said, {"nbest": [[h, 1.0] for h in nbest], "speaker": SPEAKER}))
        t1 = time.perf_counter()
        for _ in range(args.frames):
            live.idle(dt)
        if not args.frames:
            live.frame(t + args.gap)  # fusion windows close; nobody works off the queue
        t += args.gap
        own.append(t1 - t0)
        total.append(time.perf_counter() - t0)
        if i + 1 in points:
            gc.collect()
            rows.append((i + 1, rss_mb(), rss_mb(children=False), 1000 * statistics.median(own[-WINDOW:]),
                         1000 * statistics.median(total[-WINDOW:]), len(live.robot.queue),
                         len(live.interface.mentioned)))
    wall = time.perf_counter() - wall
    live.finish()
    session = live.result()

    print(f"long session: {n:,} commands, one every {args.gap:g} s of simulated time, "
          f"{args.frames} robot frames between two; {wall:.0f} s wall, {t:,.0f} s simulated")
    print(f"{'commands':>9} {'RSS MB':>8} {'(this process)':>15} {'ms/command':>11} {'with robot':>11} {'queue':>6} "
          f"{'mentions':>9}")
    for done, mb, own_mb, ms, ms_all, queue, mentions in rows:
        print(f"{done:>9,} {mb:>8.1f} {own_mb:>15.1f} {ms:>11.2f} {ms_all:>11.2f} {queue:>6} {mentions:>9}")
    print(f"goals: {counts['goal']:,} started, {counts['goal done']:,} done, {counts['goal given up']:,} given up, "
          f"{counts['goal merged']:,} merged, {counts['refused']:,} refused aloud, "
          f"{counts['goal dropped']:,} dropped at the end (an event each; Session.dropped: {len(session.dropped)}); "
          f"{sum(counts[s] for s in SOURCES):,} events in all")

    first, last = rows[0], rows[-1]
    growth = last[1] - first[1]
    slower = last[3] / first[3] if first[3] else 1.0
    most_ms = args.max_slowdown * first[3] + 0.5  # the most the last point's median command may cost
    failed = []
    if growth > args.max_growth_mb:
        own_growth = last[2] - first[2]
        failed.append(f"memory grew {growth:.1f} MB from {first[0]:,} to {last[0]:,} commands "
                      f"(goal: at most {args.max_growth_mb:g}): {own_growth:+.1f} MB in this process, "
                      f"{growth - own_growth:+.1f} MB in its children (the rule engine)")
    if last[3] > most_ms:
        failed.append(f"a command costs {slower:.2f}x as much at {last[0]:,} as at {first[0]:,} "
                      f"(goal: at most {args.max_slowdown:g}x + 0.5 ms)")
    if counts["goal"] != counts["goal done"] + counts["goal given up"] + counts["goal dropped"]:
        failed.append("a goal started and never ended in an event")
    for f in failed:
        print(f"MISSED: {f}")
    if not failed:
        print(f"flat: memory {growth:+.1f} MB (goal {args.max_growth_mb:g}), cost per command x{slower:.2f} "
              f"(goal {args.max_slowdown:g}x) from {first[0]:,} to {last[0]:,} commands")
    if args.plot:
        memory: list[Bar] = []
        cost: list[Bar] = []
        for done, mb, own_mb, ms, ms_all, _, _ in rows:
            at_end = done == last[0]  # the goals are the last point's, against the first's
            memory += [Bar(f"{done:,} commands: RSS", mb, " MB", first[1] + args.max_growth_mb if at_end else None,
                           True, text=f"{mb:.1f} MB"),
                       Bar(f"{done:,} commands: this process", own_mb, " MB", text=f"{own_mb:.1f} MB")]
            cost += [Bar(f"{done:,} commands: its own work", ms, " ms", most_ms if at_end else None, True,
                         text=f"{ms:.2f} ms"),
                     Bar(f"{done:,} commands: with robot", ms_all, " ms", text=f"{ms_all:.2f} ms")]
        groups = [FigureGroup(f"memory, process and children (goal: at most +{args.max_growth_mb:g} MB)", memory),
                  FigureGroup(f"median ms per command, last {WINDOW} (goal: at most {args.max_slowdown:g}x + 0.5 ms)",
                              cost)]
        drawn = figures("a long session: memory and cost per command flat", groups, args.plot, columns=2,
                        subtitle=f"{n:,} commands, one every {args.gap:g} s simulated, {args.frames} robot frames "
                                 "between two")
        print(f"plot: {drawn}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
