"""Script recognition from partial observation (issue 13 part 2): the plan-recognition
protocol of Ramirez & Geffner (2009) and Pereira et al. (2017). For each script, episodes are
drawn by living it through (each step an act with its variables bound to things of the right
categories, a person as the actor, optional steps kept or left out at random); a share of the
acts (10, 30, 50, 70, 100%) is observed, in order, and the tracker says which script is going
on. Two readers, side by side on the same episodes:

- **evidence**: the tracker as the robot runs it (``scripts.ACTIVATE``: evidence over the
  steps seen, a walk into a room half a sign, requests that name nothing no sign);
- **baseline**: the script with the most of its required steps seen (ties: none).

An episode is right when the reader names its script after the acts seen, and "none" is
counted apart (the reader has not committed; wrong is naming another script). The episodes
are drawn from the script library itself, as the protocol does from its domain: a measure of
how early each reader commits and how often wrongly, not of the scripts' fit to real people
(the dialogue and replay benchmarks measure that).

Goals (the evidence reader): wrong <= 5% at every share observed; right >= 90% from 70% on.

    .venv/bin/python benchmarks/script_recognition.py [--episodes 40] [--seed 1] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import random
import sys
from collections.abc import Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from virbot_vr.core.cd import CD, NIL, match, substitute, variables  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.core.vocabulary import Kind  # noqa: E402
from virbot_vr.language.understanding import load_language  # noqa: E402
from virbot_vr.mind.scripts import Script, ScriptTracker, load_scripts  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

LEVELS = (0.1, 0.3, 0.5, 0.7, 1.0)
MAX_WRONG = 0.05
MIN_RIGHT_FROM_70 = 0.90
PEOPLE = ("mother", "father")


def episode(script: Script, rng: random.Random, vocabulary) -> list[CD]:
    """One way of living ``script`` through: its acts (not the robot's) in order."""
    actor = rng.choice(PEOPLE)
    bindings: dict[str, object] = {script.actor: actor}
    acts = []
    for step in script.steps:
        if "robot" in step.flags or ("optional" in step.flags and rng.random() < 0.5):
            continue
        pattern = rng.choice(step.cds)
        for var in sorted(variables(pattern)):
            if var in bindings:
                continue
            cats = script.types.get(var)
            if var.endswith("-hands"):
                bindings[var] = f"{actor}-hands"
            elif cats:
                things = sorted(e.name for e in vocabulary if any(vocabulary.in_category(e.name, c) for c in cats))
                bindings[var] = rng.choice(things) if things else NIL
            elif var.endswith("-place"):
                bindings[var] = rng.choice(sorted(e.name for e in vocabulary.of_kind(Kind.ROOM)))
            else:
                people = [p for p in PEOPLE if p != actor]
                bindings[var] = rng.choice(people)
        acts.append(substitute(pattern, bindings))  # type: ignore[arg-type]
    return acts


def baseline(scripts: dict[str, Script], acts: Sequence[CD]) -> str:
    """The script with the most required steps seen; none on a tie or with nothing seen."""
    counts = {}
    for s in scripts.values():
        required = [st for st in s.steps if not {"optional", "robot"} & st.flags]
        counts[s.name] = sum(any(match(p, a) is not None for a in acts for p in st.cds) for st in required)
    best = max(counts.values(), default=0)
    winners = [n for n, c in counts.items() if c == best]
    return winners[0] if best and len(winners) == 1 else "none"


def evidence(scripts: dict[str, Script], language, acts: Sequence[CD]) -> str:
    tracker = ScriptTracker(scripts, language)
    actor = ""
    for t, act in enumerate(acts):
        tracker.observe(act, float(t))
        actor = str(act.get("ACTOR"))
    inst = tracker.active.get(actor)
    if inst is not None and not inst.steps and tracker.finished:
        return tracker.finished[-1].script.name  # it just ended and handed over to the next, unseen yet
    return inst.script.name if inst is not None else "none"


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=40, help="episodes per script (default 40)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table's figures into this PNG")
    args = ap.parse_args(argv)
    language = load_language("kitchen")
    scripts = load_scripts(language)
    rng = random.Random(args.seed)
    episodes = [(s.name, episode(s, rng, language.vocabulary)) for s in scripts.values()
                for _ in range(args.episodes)]
    print(f"script recognition: {len(episodes)} episodes ({args.episodes} per script, seed {args.seed}); "
          "right / none / wrong")
    print(f"{'observed':>9}  {'evidence':>22}  {'baseline (required steps)':>26}")
    missed = []
    bars: dict[str, list[Bar]] = {"evidence": [], "baseline": []}
    for level in LEVELS:
        tally = {"evidence": [0, 0, 0], "baseline": [0, 0, 0]}
        for i, (truth, acts) in enumerate(episodes):
            k = max(1, round(level * len(acts)))
            seen = sorted(random.Random(f"{args.seed}/{i}/{level}").sample(range(len(acts)), k))
            part = [acts[j] for j in seen]
            for name, said in (("evidence", evidence(scripts, language, part)), ("baseline", baseline(scripts, part))):
                tally[name][0 if said == truth else 1 if said == "none" else 2] += 1
        row = [f"{level:>8.0%} "]
        for name in ("evidence", "baseline"):
            r, n, w = tally[name]
            row.append(" ".join(f"{100 * x / len(episodes):5.1f}%" for x in (r, n, w)))
            goals = {"right": (MIN_RIGHT_FROM_70 if level >= 0.7 else None, False), "none": (None, False),
                     "wrong": (MAX_WRONG, True)} if name == "evidence" else {}
            for said, x in zip(("right", "none", "wrong"), (r, n, w)):
                goal, at_most = goals.get(said, (None, False))
                bars[name].append(Bar(f"{level:.0%} observed: {said}", 100 * x / len(episodes), "%",
                                      None if goal is None else 100 * goal, at_most, f"{100 * x / len(episodes):.1f}%"))
        print(row[0] + "  " + "   ".join(row[1:]))
        r, _, w = tally["evidence"]
        if w > MAX_WRONG * len(episodes) or (level >= 0.7 and r < MIN_RIGHT_FROM_70 * len(episodes)):
            missed.append(f"{level:.0%}")
    print(f"goals: {'MISSED at ' + ', '.join(missed) if missed else 'met'} (wrong <= {MAX_WRONG:.0%} at every "
          f"share, right >= {MIN_RIGHT_FROM_70:.0%} from 70% observed)")
    if args.plot:
        groups = [FigureGroup("evidence (the tracker as the robot runs it)", bars["evidence"]),
                  FigureGroup("baseline (the most required steps seen)", bars["baseline"])]
        drawn = figures("script recognition from partial observation", groups, args.plot, columns=2,
                        subtitle=f"{len(episodes)} episodes ({args.episodes} per script, seed {args.seed})")
        print(f"plot: {drawn}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
