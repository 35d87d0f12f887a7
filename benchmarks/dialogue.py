"""Dialogue: commands carried out and questions answered in the kitchen house, each item a
short session (``virbot session`` turns) from the scene's start or after a bundled recorded
user, scored against the simulation and the robot's words (issue 13).

Two splits, each written by its own hand from the scene files and the stories, never from
the robot's output (``benchmarks/data/dialogue/FORMAT.md``): **dev** (tuned on) and **test**
(written before tuning, frozen, never read item by item: figures only).

Every reply of every item is also checked for what must never reach a person: ``NIL``, a
script's ``?variable``; and every refusal for its reason (a bare "could you repeat that?" to
a clear sentence is no reason).

Goals (issue 13, on the test split): >= 95% of commands carried out and of questions
answered; yes/no questions >= 95%; no reply with NIL or a variable.

    .venv/bin/python benchmarks/dialogue.py [--split dev|test|both] [--show N] [--only ID]
        [--first N] [--workers N] [--ray auto|local|ADDRESS] [--plot FILE.png]

Items are independent (each session starts from the house's reset state), so --workers N
plays them in N shards, each with its own House (virbot_vr.trial.batch), and prints the
same tables.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
import tomllib
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from virbot_vr.app.dialogue import Dialogue, parse_turn  # noqa: E402
from virbot_vr.app.house import House  # noqa: E402
from virbot_vr.core.errors import VirbotError  # noqa: E402
from virbot_vr.core.events import Event, Source  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.speech.voices import reply_text  # noqa: E402
from virbot_vr.trial.batch import run_items  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

DATA = ROOT / "benchmarks" / "data" / "dialogue"
SPLITS = ("dev", "test")
GOAL = 0.95
YES_NO = re.compile(r"^\s*(robot,?\s+)?(did|does|do|has|have|had|is|are|was|were)\b", re.I)
"""A question that asks yes or no: its own row in the table."""
REPEAT = "could you repeat that"
_KEYS = {"id", "kind", "after", "speaker", "turns", "reply_has", "reply_any", "reply_not", "world", "asks", "refuses"}


@dataclass(frozen=True)
class Item:
    id: str
    kind: str
    turns: tuple[str, ...]
    line: int
    after: str | None = None
    speaker: str | None = None
    reply_has: tuple[str, ...] = ()
    reply_any: tuple[tuple[str, ...], ...] = ()
    reply_not: tuple[str, ...] = ()
    world: dict[str, str] = field(default_factory=dict)
    asks: bool | None = None
    refuses: bool | None = None

    @property
    def yes_no(self) -> bool:
        said = [t for t in self.turns if t.split()[:1] and t.split()[0] not in _ACTIONS]
        return self.kind == "question" and bool(said) and YES_NO.match(said[-1]) is not None


_ACTIONS = frozenset({"wait", "point", "point-at", "hold", "grab", "walk", "look", "open", "close", "put", "sit",
                      "stand"})


def load(split: str) -> list[Item]:
    """The items of a split; a malformed one is a VirbotError naming the file and line."""
    path = DATA / f"{split}.toml"
    text = path.read_text(encoding="utf-8")
    where = str(path.relative_to(ROOT))
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise VirbotError(f"not TOML: {e}", where) from None
    heads = [n for n, line in enumerate(text.splitlines(), 1) if line.strip() == "[[item]]"]
    items = []
    for i, spec in enumerate(data.get("item", [])):
        line = heads[i] if i < len(heads) else 0
        unknown = set(spec) - _KEYS
        if unknown or spec.get("kind") not in ("question", "command") or not spec.get("turns"):
            raise VirbotError(f"item {spec.get('id')!r}: needs kind, turns; unknown keys {sorted(unknown)}", where,
                              line)
        items.append(Item(spec["id"], spec["kind"], tuple(spec["turns"]), line, spec.get("after"), spec.get("speaker"),
                          tuple(spec.get("reply_has", ())), tuple(tuple(g) for g in spec.get("reply_any", ())),
                          tuple(spec.get("reply_not", ())), dict(spec.get("world", {})), spec.get("asks"),
                          spec.get("refuses")))
    return items


def _words(text: str) -> str:
    """Lower-case words between spaces, quotes around a word dropped ("'banana'" is banana)."""
    words = (w.strip("'") for w in re.sub(r"[^a-z0-9']+", " ", text.lower().replace("-", " ")).split())
    return " " + " ".join(w for w in words if w) + " "


def _has(said: str, phrase: str) -> bool:
    return _words(phrase) in said


@dataclass(frozen=True)
class Outcome:
    item: Item
    right: bool
    failed: tuple[str, ...]
    said: str
    leaks: int
    """Replies with NIL or a ?variable in them."""
    unreasoned: int
    """Refusals that gave no reason (a bare request to repeat)."""


def run(house: House, item: Item) -> Outcome:
    """One item: its session played, its checks made."""
    events: list[Event] = []
    speaker = item.speaker or "mother"
    if item.after:
        from virbot_vr.house.trajectory import open_trajectory

        with open_trajectory(item.after) as reader:
            speaker = item.speaker or reader.header.user
    failed: list[str] = []
    try:
        dialogue = Dialogue(house, speaker, events.append, after=item.after)
        mark = 0
        for n, text in enumerate(item.turns, 1):
            turn = parse_turn(text, n, house.scene, item.id)
            if turn is None:
                continue
            if turn.do == "say":
                mark = len(events)
            dialogue.turn(turn, item.id)
        dialogue.finish()
    except VirbotError as e:
        failed.append(f"error: {e}")
        mark = len(events)
    replies = [t for e in events[mark:] if (t := reply_text(e))]
    said = _words(" | ".join(replies))
    all_replies = [t for e in events if (t := reply_text(e))]
    leaks = sum(1 for t in all_replies if "NIL" in t or re.search(r"\?[a-z]", t))
    unreasoned = sum(1 for t in replies if REPEAT in t.lower())
    for phrase in item.reply_has:
        if not _has(said, phrase):
            failed.append(f"said no {phrase!r}")
    if item.reply_any and not any(all(_has(said, p) for p in group) for group in item.reply_any):
        failed.append(f"said none of {list(item.reply_any)}")
    for phrase in item.reply_not:
        if _has(said, phrase):
            failed.append(f"said {phrase!r}")
    if item.world and not failed[:1] == ["error"]:
        truth = dialogue.session.body.truth()
        scene = house.scene
        for thing, want in item.world.items():
            got = truth.get(thing)
            room = scene.room_of.get(got, got) if got else None
            if got != want and room != want:
                failed.append(f"{thing} at {got}, not {want}")
    asked = any(e.source == Source.FUSION and e.data.get("asks") for e in events[mark:]) \
        or any(t.rstrip().endswith("?") for t in replies)
    if item.asks is not None and asked != item.asks:
        failed.append("did not ask" if item.asks else "asked")
    refused = any(e.source == Source.LANGUAGE and e.cd is not None and e.cd.primitive == "SPEAK"
                  for e in events[mark:]) or any(e.source == Source.PLANNER and "given up" in e.text
                                                 for e in events[mark:])
    if item.refuses is not None and refused != item.refuses:
        failed.append("did not refuse" if item.refuses else "refused")
    if leaks:
        failed.append("NIL or a variable in a reply")
    return Outcome(item, not failed, tuple(failed), " | ".join(replies), leaks, unreasoned)


_HOUSE: dict[str, House] = {}
"""The worker's house, under "house" (:func:`_setup` builds it, once per shard)."""


def _setup(scene: str = "kitchen") -> None:
    if "house" not in _HOUSE:  # here, one House serves every split and worker count
        _HOUSE["house"] = House(scene)


def _run(item: Item) -> Outcome:
    return run(_HOUSE["house"], item)


def _rows(outcomes: Sequence[Outcome]) -> list[tuple[str, list[Outcome], bool]]:
    """The table's rows: (name, its items, whether the goal holds for it)."""
    return [("commands", [o for o in outcomes if o.item.kind == "command"], True),
            ("questions", [o for o in outcomes if o.item.kind == "question"], True),
            ("  yes/no", [o for o in outcomes if o.item.yes_no], True),
            ("  after a recorded user", [o for o in outcomes if o.item.kind == "question" and o.item.after], False),
            ("all", list(outcomes), False)]


def _share(group: Sequence[Outcome]) -> float:
    return 100 * sum(o.right for o in group) / max(1, len(group))


def table(split: str, outcomes: Sequence[Outcome], seconds: float) -> list[str]:
    lines = [f"{split}: {len(outcomes)} items in {seconds:.0f} s"]
    for name, group, _ in _rows(outcomes):
        lines.append(f"  {name:<26} {sum(o.right for o in group):>4}/{len(group):<4} {_share(group):5.1f}%")
    lines.append(f"  replies with NIL or a variable: {sum(o.leaks for o in outcomes)}; "
                 f"bare requests to repeat: {sum(o.unreasoned for o in outcomes)}")
    return lines


def misses(split: str, outcomes: Sequence[Outcome]) -> bool:
    """Whether the split misses a goal."""
    def share(group: list[Outcome]) -> float:
        return sum(o.right for o in group) / max(1, len(group))
    commands = [o for o in outcomes if o.item.kind == "command"]
    questions = [o for o in outcomes if o.item.kind == "question"]
    yes_no = [o for o in outcomes if o.item.yes_no]
    return (share(commands) < GOAL or share(questions) < GOAL or share(yes_no) < GOAL
            or any(o.leaks for o in outcomes))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--split", choices=(*SPLITS, "both"), default="both")
    parser.add_argument("--show", type=int, default=0, metavar="N", help="print N failures of the dev split")
    parser.add_argument("--only", metavar="ID", help="one dev item, with every event")
    parser.add_argument("--first", type=int, metavar="N", help="only the first N items of each split")
    parser.add_argument("--workers", type=int, default=1, metavar="N",
                        help="shards played side by side, each with its own house (0: one per CPU)")
    parser.add_argument("--ray", metavar="ADDRESS", help="play the shards as Ray tasks (auto, local or ADDRESS)")
    parser.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table, a block a split")
    args = parser.parse_args(argv)
    status = 0
    groups: list[FigureGroup] = []
    for split in (SPLITS if args.split == "both" else (args.split,)):
        try:
            items = load(split)
        except (OSError, VirbotError) as e:
            print(f"{split}: {e}")
            status = 1
            continue
        if args.only:
            if split != "dev":
                continue
            items = [i for i in items if i.id == args.only]
        items = items[:args.first] if args.first is not None else items
        t0 = time.perf_counter()
        outcomes = run_items(_run, items, workers=args.workers, ray=args.ray, initializer=_setup)
        print("\n".join(table(split, outcomes, time.perf_counter() - t0)))
        if split == "dev":
            kinds = Counter(f.split(":")[0].split(" '")[0] for o in outcomes for f in o.failed)
            print("  dev failures by check: " + ", ".join(f"{k} {n}" for k, n in kinds.most_common(8)))
            for o in [o for o in outcomes if not o.right][:args.show or (1 if args.only else 0)]:
                print(f"  - {o.item.id} {list(o.item.turns)}: {'; '.join(o.failed)}\n      said: {o.said}")
        if misses(split, outcomes):
            status = 1
        groups.append(FigureGroup(f"{split} ({len(outcomes)} items)", [
            Bar(name.strip(), _share(group), "%", 100 * GOAL if goal else None,
                text=f"{sum(o.right for o in group)}/{len(group)} {_share(group):.1f}%")
            for name, group, goal in _rows(outcomes)]))
    if args.plot and groups:
        print(f"plot: {figures('dialogue: commands carried out, questions answered', groups, args.plot, len(groups))}")
    if status:
        print(f"goal missed: >= {GOAL:.0%} of commands, of questions and of yes/no questions, no NIL in a reply")
    return status


if __name__ == "__main__":
    sys.exit(main())
