"""Fusion and script matching cost: CDs fused per second, and the script work per utterance
with 100 scripts loaded (target: under 1 ms per utterance).

Fusion: `Fusion.fuse` (the CLIPS rules of fusion/, reset for each command) on the paper's
"put the newspaper over there" and on "bring me that", each with the speaker pointing, in the
kitchen scene's start state with its furniture placed in rooms too (38 `at` facts).

Scripts: 100 script files are generated into a temporary folder, 25 variants of each shipped
script with other names, places and objects (the fridge and the cupboard swapped, the dining
table a kitchen table, the glass a cup...), in the same .cd format, and loaded with
`load_scripts(language, folder)`. A morning in the house (the mother making breakfast, the
father reading, questions, tidying up) is then replayed as the interface does it: for each
utterance the context choice over its N-best list (`tracker.accept(tracker.context(...))`
and `Language.choose`), then `ScriptTracker.observe` of what was said and of each command,
then `goals`; for each percept one `observe`. An utterance's time is all of that (its
reading included); percepts are timed apart. The 4 shipped scripts are timed the same way
for comparison.

    .venv/bin/python benchmarks/fusion_cost.py [--seconds S] [--scripts N] [--passes P] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import re
import statistics
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from virbot_vr.core.cd import CD, Quote, parse
from virbot_vr.core.files import data_path, png_path
from virbot_vr.core.world import WorldState
from virbot_vr.house.loader import load_scene
from virbot_vr.language.understanding import Language, load_language
from virbot_vr.mind.fusion import Fusion, Timed
from virbot_vr.mind.interface import QUESTIONS
from virbot_vr.mind.scripts import ScriptTracker, load_scripts
from virbot_vr.viewer.plots import Bar, FigureGroup, figures

TARGET_MS = 1.0

# ------------------------------------------------------------------------------ 100 scripts

_ROOMS = ("kitchen", "dining-room", "living-room", "bedroom", "hallway", "bathroom")
_CHOICES: dict[str, Sequence[str]] = {
    # each variant g takes the g-th choice (cyclically) for every atom the scripts use
    "kitchen": _ROOMS,
    "dining-room": _ROOMS[1:] + _ROOMS[:1],
    "living-room": _ROOMS[2:] + _ROOMS[:2],
    "dining-table": ("dining-table", "kitchen-table", "coffee-table", "counter", "nightstand"),
    "coffee-table": ("coffee-table", "nightstand", "shelf", "dining-table"),
    "sofa": ("sofa", "chair", "bed"),
    "chair": ("chair", "sofa", "bed"),
    "fridge": ("fridge", "cupboard"),
    "cupboard": ("cupboard", "fridge"),
    "sink": ("sink", "counter", "stove"),
    "glass": ("glass", "cup", "bowl", "plate"),
    "remote": ("remote", "book", "keys", "mail"),
}
# a whole atom: not part of a hyphenated word (kitchen-tool) nor of a ?variable
_ATOM = re.compile(r"(?<![\w?-])(" + "|".join(sorted(map(re.escape, _CHOICES), key=len, reverse=True))
                   + r")(?![\w-])")


def variant(text: str, base: str, g: int) -> str:
    """Script file text ``text`` (of script ``base``) as variant ``g``: renamed, its `next`
    pointing at the same variant of the next script, places and objects substituted."""
    out = []
    for line in text.splitlines():
        if line.startswith("script:"):
            line = f"script: {base}-{g:02d}"
        elif line.startswith("next:"):
            nxt = line.split(":", 1)[1].strip()
            line = line if nxt == "none" else f"next: {nxt}-{g:02d}"
        elif line.startswith("title:"):
            line = f"{line} (variant {g})"
        elif not line.lstrip().startswith(";"):
            line = _ATOM.sub(lambda m: _CHOICES[m.group()][g % len(_CHOICES[m.group()])], line)
        out.append(line)
    return "\n".join(out) + "\n"


def write_scripts(folder: Path, n: int) -> int:
    """``n`` script files in ``folder``: variants 0, 1, ... of each shipped script in turn
    (n a multiple of their number keeps every `next` resolvable). Returns how many."""
    shipped = sorted(data_path("scripts_cd").glob("*.cd"))
    groups = -(-n // len(shipped))
    written = 0
    for g in range(groups):
        for path in shipped:
            if written == n:
                return written
            (folder / f"{path.stem}-{g:02d}.cd").write_text(variant(path.read_text(encoding="utf-8"), path.stem, g),
                                                            encoding="utf-8")
            written += 1
    return written


# ------------------------------------------------------------------------------ the morning

@dataclass(frozen=True)
class Said:
    speaker: str
    nbest: tuple[str, ...]


MORNING: tuple[Said | CD, ...] = (
    parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM hallway) (TO kitchen))"),
    Said("mother", ("robot come to the chicken", "robot come to the kitchen")),
    Said("mother", ("I will make breakfast",)),
    parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM kitchen) (TO fridge))"),
    parse("(MOVE (ACTOR mother) (OBJECT mother-hands) (TO fridge-handle))"),
    parse("(PROPEL (ACTOR mother) (OBJECT fridge) (FROM mother-hands))"),
    parse("(GRASP (ACTOR mother) (OBJECT milk) (FROM fridge) (TO mother-hands))"),
    Said("mother", ("bring me a grass", "bring me a glass", "bring me a class")),
    parse("(PTRANS (ACTOR father) (OBJECT father) (FROM hallway) (TO sofa))"),
    Said("father", ("give me the pepper", "give me the paper")),
    parse("(ATTEND (ACTOR father) (OBJECT eyes) (TO newspaper))"),
    Said("mother", ("where is the mail", "where is the milk")),
    parse("(GRASP (ACTOR mother) (OBJECT eggs) (FROM fridge) (TO mother-hands))"),
    Said("mother", ("pass me the pen", "pass me the pan")),
    Said("father", ("bring me the milk", "bring me the mail")),
    Said("father", ("what is the mother doing",)),
    Said("mother", ("the food is ready",)),
    parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM kitchen) (TO dining-table))"),
    parse("(GRASP (ACTOR mother) (OBJECT bread) (FROM dining-table) (TO mother-hands))"),
    Said("mother", ("did the mother use a glass for the milk",)),
    Said("mother", ("bring me some serial", "bring me some cereal")),
    parse("(INGEST (ACTOR mother) (OBJECT bread))"),
    Said("mother", ("you can clear the table",)),
    Said("mother", ("put the planes in the sink", "put the plates in the sink")),
    parse("(GRASP (ACTOR mother) (OBJECT plate) (FROM dining-table) (TO mother-hands))"),
    parse("(PTRANS (ACTOR mother) (OBJECT plate) (FROM dining-table) (TO sink))"),
    Said("mother", ("put the mail in the fridge", "put the milk in the fridge")),
    Said("father", ("who has the newspaper",)),
    Said("mother", ("the kitchen is clean",)),
)


def utterance(tracker: ScriptTracker, language: Language, said: Said, t: float) -> float:
    """What the interface does with an utterance (``Interface.speech``), fusion apart: the
    context choice, then the scripts observe what was said and each command; questions are
    answered from the scripts. Returns the seconds the context choice took."""
    t0 = time.perf_counter()
    context = tracker.accept(tracker.context(said.speaker))
    choice = language.choose(said.nbest, said.speaker, context)
    choosing = time.perf_counter() - t0
    if choice.chosen is None:  # perhaps what a script expects someone to say
        for h in said.nbest:
            if tracker.observe(CD.of("SPEAK", actor=said.speaker, object=Quote(h), to="robot"), t):
                break
    else:
        tracker.observe(CD.of("SPEAK", actor=said.speaker, object=Quote(choice.chosen.hypothesis), to="robot"), t)
        for cd in choice.chosen.cds:
            if cd.primitive in QUESTIONS or cd.get("MODE") == "?":
                tracker.answer(cd)  # questions are answered, not observed
                continue
            tracker.observe(CD.of("SPEAK", actor=said.speaker, object=cd, to="robot"), t)
            tracker.observe(cd, t)
    tracker.goals(t)
    return choosing


@dataclass(frozen=True)
class Timings:
    said_ms: list[float]
    """Each utterance, all of it (context choice and script matching)."""
    choice_ms: list[float]
    """Each utterance's context choice alone (reading its N-best list in context)."""
    seen_ms: list[float]
    """Each percept's observe (and goals)."""
    events: int
    """Script events of one morning, and the scripts it left active or finished."""


def time_morning(scripts: dict, language: Language, passes: int) -> Timings:
    """The morning replayed ``passes`` times, each with a fresh tracker, every step timed."""
    said_ms, choice_ms, seen_ms, events = [], [], [], 0
    clock = time.perf_counter
    for p in range(passes):
        tracker = ScriptTracker(scripts, language)
        for i, item in enumerate(MORNING):
            t = float(i)
            t0 = clock()
            if isinstance(item, Said):
                choosing = utterance(tracker, language, item, t)
                said_ms.append((clock() - t0) * 1000)
                choice_ms.append(choosing * 1000)
            else:
                got = tracker.observe(item, t)
                tracker.goals(t)
                seen_ms.append((clock() - t0) * 1000)
                if p == 0:
                    events += len(got)
        if p == 0:
            events += len(tracker.finished) + len(tracker.active)
    return Timings(said_ms, choice_ms, seen_ms, events)


def _p95(xs: list[float]) -> float:
    return statistics.quantiles(xs, n=20)[-1]


# ------------------------------------------------------------------------------ fusion

def fusion_world() -> WorldState:
    """The kitchen scene's start (21 objects, 3 agents), each furniture item placed in its
    room as well: 38 `at` facts for fusion."""

    world = load_scene().initial_world()
    furniture = {f: r for f, r in world.room_of.items() if f != r}
    return WorldState(at={**furniture, **world.at}, room_of=world.room_of, agents=world.agents,
                      open=world.open)


def point(t: float, who: str, target: str) -> Timed:
    return Timed(t, parse(f"(ATTEND (ACTOR {who}) (OBJECT hand) (FROM NIL) (TO {target}))"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="how long to keep fusing")
    ap.add_argument("--scripts", type=int, default=100, help="how many scripts to generate and load")
    ap.add_argument("--passes", type=int, default=100, help="how many times to replay the morning")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table's figures into this PNG")
    args = ap.parse_args(argv)
    language = load_language()

    # -- fusion
    fusion = Fusion(language.vocabulary)
    world = fusion_world()
    cases = [(language.read("put the newspaper over there", "father").cds[0], "father",
              [point(10.8, "father", "coffee-table")]),
             (language.read("bring me that", "mother").cds[0], "mother", [point(10.4, "mother", "cup")])]
    mentioned = [Timed(4.0, parse("(ATRANS (ACTOR robot) (OBJECT milk) (TO mother))"))]
    for command, speaker, gestures in cases:
        fused = fusion.fuse(command, 10.0, 11.5, speaker, gestures, world, mentioned)
        print(f"fusion: {command}  + pointing at {gestures[0].cd.get('TO')}  ->  {fused.cd}")
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < args.seconds:
        for command, speaker, gestures in cases:
            fusion.fuse(command, 10.0, 11.5, speaker, gestures, world, mentioned)
        n += len(cases)
    rate = n / (time.perf_counter() - t0)
    print(f"fusion: {rate:,.0f} CDs fused/s ({1000 / rate:.3f} ms each; world state of {len(world.at)} "
          f"`at` facts, {len(cases)} commands alternating, {n:,} fused)")

    # -- scripts
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        written = write_scripts(folder, args.scripts)
        t0 = time.perf_counter()
        many = load_scripts(language, folder)
        load_ms = (time.perf_counter() - t0) * 1000
    assert len(many) == written
    for label, scripts in ((f"{len(many)} scripts", many),
                           (f"{len(load_scripts(language))} shipped", load_scripts(language))):
        time_morning(scripts, language, 2)  # warm up
        results[label] = time_morning(scripts, language, args.passes)
    said_n = sum(isinstance(x, Said) for x in MORNING)
    print(f"scripts: {len(many)} generated and loaded in {load_ms:.0f} ms; a morning of {said_n} "
          f"utterances and {len(MORNING) - said_n} percepts replayed {args.passes} times")
    print(f"{'per step, ms':16s} {'utterance median':>16s} {'p95':>6s}   {'its context choice':>18s} {'p95':>6s}"
          f"   {'percept median':>14s} {'p95':>6s}   {'script events':>13s}")
    for label, r in results.items():
        print(f"{label:16s} {statistics.median(r.said_ms):16.3f} {_p95(r.said_ms):6.3f}   "
              f"{statistics.median(r.choice_ms):18.3f} {_p95(r.choice_ms):6.3f}   "
              f"{statistics.median(r.seen_ms):14.3f} {_p95(r.seen_ms):6.3f}   {r.events:13d}")
    said_ms = results[f"{len(many)} scripts"].said_ms
    med, p95 = statistics.median(said_ms), _p95(said_ms)
    verdict = "met" if p95 < TARGET_MS else ("MISSED at p95" if med < TARGET_MS else "MISSED")
    print(f"target: under {TARGET_MS:g} ms per utterance with {len(many)} scripts: {verdict} "
          f"(median {med:.3f} ms, p95 {p95:.3f} ms)")
    if args.plot:
        groups = []
        for label, r in results.items():
            goal = TARGET_MS if label == f"{len(many)} scripts" else None
            steps = [("utterance", r.said_ms, goal), ("its context choice", r.choice_ms, None),
                     ("percept", r.seen_ms, None)]
            groups.append(FigureGroup(f"{label}: ms per step ({r.events} script events)", [
                bar for what, ms, target in steps for bar in (
                    Bar(f"{what} median", statistics.median(ms), " ms", target, True,
                        text=f"{statistics.median(ms):.3f} ms"),
                    Bar(f"{what} p95", _p95(ms), " ms", target, True, text=f"{_p95(ms):.3f} ms"))]))
        groups.append(FigureGroup("fusion: CDs fused per second",
                                  [Bar("Fusion.fuse", rate, " /s", text=f"{rate:,.0f} /s")]))
        drawn = figures("fusion and script matching cost", groups, args.plot, columns=2,
                        subtitle=f"a morning of {said_n} utterances and {len(MORNING) - said_n} percepts, "
                                 f"{args.passes} passes; {len(many)} scripts loaded in {load_ms:.0f} ms")
        print(f"plot: {drawn}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
