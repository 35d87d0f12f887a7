"""Mutation check: each mutant is one small change to the code or the rules that breaks a
behaviour the project claims; the test suite must fail on every one (issue 17, part 5).

Issue 17 names six that once survived the suite; the rest are changes of the same kind to
the core modules (a threshold, a rule, a branch). For each mutant a copy of the working
tree is made, the one change applied, and the test files that cover its module run
(``PYTHONPATH`` puts the copy ahead of the editable install); it is *killed* when a test
fails. A mutant whose text is no longer in its file is an error of this list, reported as
such, never counted as killed.

    .venv/bin/python tools/mutants.py [--only NAME] [--list]

Exit 1 when a mutant survives or cannot be applied.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Mutant:
    name: str
    breaks: str
    """The behaviour it breaks, as the project claims it."""
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


_OMNISCIENT = '''        self.beliefs = self._glance(self.beliefs)
        for thing, place in self._truth()[0].items():
            self.beliefs = self.beliefs.saw(thing, place, self.sim.t, How.PERCEIVED)'''

MUTANTS = (
    # -- the six of issue 17
    Mutant("person-pointing", "pointing at a person fills the TO of a hand-over", "fusion/fusion.clp",
           "(assert (wants (slot to) (role person) (why two-people))))",
           "(assert (wants (slot to) (role nobody) (why two-people))))", ("tests/mind/test_fusion.py",)),
    Mutant("dijkstra-hops", "the movements planner takes the shortest way in metres, not in hops",
           "virbot_vr/mind/planner.py", 'return tuple(nx.dijkstra_path(g, a, b, weight="length"))',
           "return tuple(nx.dijkstra_path(g, a, b, weight=None))", ("tests/mind/test_planner.py",)),
    Mutant("required-implies-earlier", "a required script step implies the required steps before it",
           "virbot_vr/mind/scripts.py",
           'required_before = [] if "optional" in step.flags else script.steps[:index]', "required_before = []",
           ("tests/mind/test_scripts.py",)),
    Mutant("end-implies-rest", "a script's end step implies every step of it", "virbot_vr/mind/scripts.py",
           'later = script.steps if "ends" in step.flags else required_before', "later = required_before",
           ("tests/mind/test_scripts.py",)),
    Mutant("finger-only-ray", "a pointing ray runs from the eyes through the fingertip",
           "virbot_vr/house/perception.py",
           "ray = unit((1.0 - p.finger_weight) * eye_hand + p.finger_weight * finger)", "ray = unit(finger)",
           ("tests/house/test_perception.py", "tests/house/test_pointer.py")),
    Mutant("omniscient-robot", "the robot knows only what its camera saw", "virbot_vr/body/robot.py",
           "        self.beliefs = self._glance(self.beliefs)\n        return self.beliefs.world(",
           _OMNISCIENT + "\n        return self.beliefs.world(", ("tests/mind/test_beliefs.py",)),
    # -- more of the same kind
    Mutant("no-window-after", "pointing just after the words still counts", "fusion/fusion.clp",
           "(fusion-window (before 3.0) (after 2.0))", "(fusion-window (before 3.0) (after 0.0))",
           ("tests/mind/test_fusion.py",)),
    Mutant("commit-on-any-odds", "two things nearly as likely make the robot ask", "fusion/fusion.clp",
           "(pointing-odds (commit 3.0))", "(pointing-odds (commit 1.0))", ("tests/mind/test_fusion.py",)),
    Mutant("no-this-in-hand", "'this' is what the speaker holds", "fusion/fusion.clp",
           "(command (object NIL) (deixis this) (speaker ?who)", "(command (object NIL) (deixis here) (speaker ?who)",
           ("tests/mind/test_fusion.py",)),
    Mutant("that-from-mention", "'that' is what a gesture shows, never what was said", "fusion/fusion.clp",
           "(command (object NIL) (time ?t) (deixis ~that))", "(command (object NIL) (time ?t))",
           ("tests/mind/test_fusion.py",)),
    Mutant("room-rivals-furniture", "the room around a furniture item shown with it is no rival",
           "fusion/fusion.clp", "  (within (thing ?f) (room ?room))\n  =>\n  (assert (around ?h)))",
           "  (within (thing ?f) (room ?room))\n  =>\n  (assert (beside ?h)))", ("tests/mind/test_fusion.py",)),
    Mutant("window-from-start", "the fusion window runs from the end of the words", "virbot_vr/house/perception.py",
           "    if record.end is not None:\n        return record.end",
           "    if record.end is not None:\n        return record.t",
           ("tests/house/test_perception.py",)),
    Mutant("passing-activates", "walking into a room alone activates no script", "virbot_vr/mind/scripts.py",
           "PASSING = 0.5", "PASSING = 1.0", ("tests/mind/test_scripts.py",)),
    Mutant("never-stale", "a script without a step for 15 minutes is set aside", "virbot_vr/mind/scripts.py",
           "            if not inst.ended and t - inst.last_seen > STALE_S:",
           "            if not inst.ended and t - inst.last_seen > 10 * STALE_S:", ("tests/mind/test_scripts.py",)),
    Mutant("unseen-walk-inferred", "a script infers no walk of a watched person the world contradicts",
           "virbot_vr/mind/scripts.py", "        to = inferred.get(\"TO\")\n        if actor not in self.watched",
           "        to = inferred.get(\"TO\")\n        return False\n        if actor not in self.watched",
           ("tests/app/test_dialogue.py",)),
    Mutant("door-yes-no-swapped", "'is the fridge open?' says yes when it is", "virbot_vr/mind/answers.py",
           'yes = "Yes" if is_open == asked_open else "No"', 'yes = "No" if is_open == asked_open else "Yes"',
           ("tests/mind/test_memory.py",)),
    Mutant("on-for-in", "a thing is in a cabinet or a room, on other furniture", "virbot_vr/core/english.py",
           "inside = place in world.doors or is_room(place, world)", "inside = is_room(place, world)",
           ("tests/core/test_english.py", "tests/mind/test_scripts.py")),
    Mutant("past-is-now", "'was the milk in the fridge?' asks about the past", "virbot_vr/mind/answers.py",
           'if world is not None and q.get("TIME") == "past" and q.primitive in ("LOC", "STATE"):',
           'if world is not None and q.get("TIME") == "never" and q.primitive in ("LOC", "STATE"):',
           ("tests/mind/test_memory.py",)),
    Mutant("follow-user-nobody", "the robot follows the tracked VR user", "virbot_vr/body/robot.py",
           "        if d.obj == self.sim.user:\n            return self._start_following_user(d)",
           "        if d.obj == self.sim.user:\n            return self._end(Status.NOBODY)",
           ("tests/app/test_dialogue.py",)),
    Mutant("pointed-thing-unseen", "the VR system sees what a pointing shows", "virbot_vr/app/session.py",
           'shown = [e.cd.get("TO"), *(n for n, _ in e.data.get("candidates", ()))]',
           'shown = [e.cd.get("OBJECT")]', ("tests/app/test_dialogue.py",)),
)


def _copy(into: Path) -> None:
    """The working tree's files that git tracks or would (not the virtual environment, not
    what .gitignore leaves out)."""
    listed = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-co", "--exclude-standard", "-z"],
                            capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, listed):
        source = ROOT / name
        if source.is_file():
            (into / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, into / name)


def _pytest(tree: Path, tests: Sequence[str]) -> int:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    return subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "--no-header", "-p", "no:cacheprovider",
                           *tests], cwd=tree, env=env, capture_output=True, text=True).returncode


def run(m: Mutant, work: Path) -> tuple[str, float]:
    """killed, survived or not applied; the seconds it took."""
    tree = work / m.name
    tree.mkdir()
    _copy(tree)
    path = tree / m.path
    text = path.read_text(encoding="utf-8")
    if text.count(m.old) != 1:
        return "not applied", 0.0
    path.write_text(text.replace(m.old, m.new), encoding="utf-8")
    t0 = time.perf_counter()
    code = _pytest(tree, m.tests)
    return ("killed" if code == 1 else "survived" if code == 0 else f"error {code}", time.perf_counter() - t0)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="run this mutant alone")
    ap.add_argument("--list", action="store_true", help="list the mutants and what each breaks")
    args = ap.parse_args(argv)
    chosen = [m for m in MUTANTS if args.only in (None, m.name)]
    if not chosen:
        print(f"mutants: no mutant {args.only!r}", file=sys.stderr)
        return 2
    if args.list:
        for m in chosen:
            print(f"{m.name:<26} {m.path}: {m.breaks}")
        return 0
    outcomes: list[str] = []
    with tempfile.TemporaryDirectory(prefix="mutants-") as work:
        clean = Path(work) / "unmutated"
        clean.mkdir()
        _copy(clean)
        if _pytest(clean, sorted({t for m in chosen for t in m.tests})) != 0:  # else a kill proves nothing
            print("mutants: the tests fail on the unmutated copy already", file=sys.stderr)
            return 2
        for m in chosen:
            outcome, seconds = run(m, Path(work))
            outcomes.append(outcome)
            print(f"{m.name:<26} {outcome:<12} {seconds:6.1f} s  {m.breaks}", flush=True)
    killed = outcomes.count("killed")
    print(f"mutation score: {killed}/{len(outcomes)} killed")
    return 0 if killed == len(outcomes) else 1


if __name__ == "__main__":
    sys.exit(main())
