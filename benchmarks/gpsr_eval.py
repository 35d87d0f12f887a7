"""RoboCup@Home GPSR commands (2024 rulebook onward) scored slot by slot, per arena and kind.

Each arena's published word lists are imported as a scene of their own (``virbot
import-arena``) and its commands read with that scene's language. Two sources of labelled
commands, written apart from the language module (docs/gpsr.md fixes the labels):

- **dev**: ``benchmarks/gpsr_generator.py`` (seed 1) and hand-written paraphrases
  (``benchmarks/data/gpsr/dev/``), the splits tuned on; and a **fresh seed** (seed 2, the
  same generator's commands never looked at);
- **test**: ``benchmarks/data/gpsr/test/*.txt``, written by hand before any tuning and frozen
  (items are added, never edited or removed), paraphrases included.

A command is right when its CDs equal the label's, in order (primitive and every slot;
slots may come in any order, NIL ones count as absent). The slot table says which slot goes
wrong, and the confusion lines what was given for what. Goals (exit 1 when missed): >= 99% of
generated commands on every arena, >= 95% of the hand-written paraphrases (dev and test), no
crash in 10,000 generated commands per arena, >= 5,000 commands read per second.

    .venv/bin/python benchmarks/gpsr_eval.py [--count N] [--show N] [--arenas DIR] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from gpsr_generator import generate  # noqa: E402

from virbot_vr.core.arena import import_arena, read_arena  # noqa: E402
from virbot_vr.core.cd import CD, NIL, Filler, parse_all  # noqa: E402
from virbot_vr.core.errors import VirbotError  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.language.understanding import Language, load_language  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

HERE = Path(__file__).resolve().parent
SHARED = HERE.parent.parent / "shared" / "benchmarks" / "gpsr" / "arenas"
"""The competitions' arenas (read from ../shared, never copied into the project)."""
OWN = HERE / "data" / "gpsr" / "arenas"
"""Arenas of the project's own, in the published layout."""
TEST = HERE / "data" / "gpsr" / "test"
DEV = HERE / "data" / "gpsr" / "dev"
"""Hand-written paraphrases to tune on (another hand than the test split's)."""
GOAL_GENERATED, GOAL_TEST, GOAL_RATE = 0.99, 0.95, 5000.0
SWEEP = 10_000
"""Generated commands per arena read only to count crashes and time the reading (seed 3)."""


@dataclass(frozen=True)
class Labelled:
    command: str
    cds: tuple[CD, ...]
    kind: str
    arena: str
    where: str


def read_labelled(path: Path) -> list[Labelled]:
    """The labelled-command format of docs/gpsr.md; a mistake is an error at file:line."""
    items: list[Labelled] = []
    arena = kind = ""
    command: tuple[str, int, str, str] | None = None  # the command, its line, and the kind and arena above it
    cds: list[CD] = []

    def close() -> None:
        if command is not None:
            text, line, kind_above, arena_above = command
            items.append(Labelled(text, tuple(cds), kind_above, arena_above, f"{path}:{line}"))

    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if line[0] in " \t":
            if command is None:
                raise VirbotError("a CD line before any command", str(path), n)
            cds.extend(parse_all(line.strip(), f"{path}:{n}"))
        elif line.startswith("@arena "):
            arena = line.split(None, 1)[1].strip()
        elif line.startswith("@kind "):
            kind = line.split(None, 1)[1].strip()
        else:
            close()
            command, cds = (line.strip(), n, kind, arena), []
    close()
    return items


@dataclass(frozen=True)
class Scored:
    item: Labelled
    got: tuple[CD, ...]
    problem: str

    @property
    def right(self) -> bool:
        return tuple(self.got) == tuple(self.item.cds) and (bool(self.item.cds) or bool(self.problem))


def score(language: Language, items: Iterable[Labelled]) -> list[Scored]:
    out = []
    for item in items:
        r = language.read(item.command)
        out.append(Scored(item, r.cds if r.ok else (), r.problem))
    return out


def _slots(cd: CD | None) -> dict[str, Filler]:
    if cd is None:
        return {}
    return {"primitive": cd.primitive, **{n: v for n, v in cd.slots if v != NIL}}


def slot_tally(scored: Sequence[Scored]) -> tuple[Counter[str], Counter[str], Counter[tuple[str, str, str]]]:
    """Per slot: how often the label has it, how often it was given right, and (slot, want,
    got) for each wrong one; CDs are compared position by position."""
    have: Counter[str] = Counter()
    right: Counter[str] = Counter()
    wrong: Counter[tuple[str, str, str]] = Counter()
    for s in scored:
        for i, want in enumerate(s.item.cds):
            got = s.got[i] if i < len(s.got) else None
            w, g = _slots(want), _slots(got)
            for slot in w.keys() | g.keys():
                have[slot] += slot in w
                if w.get(slot) == g.get(slot):
                    right[slot] += 1
                else:
                    wrong[(slot, str(w.get(slot, NIL)), str(g.get(slot, NIL)))] += 1
    return have, right, wrong


def report(title: str, scored: Sequence[Scored], show: int) -> float:
    n = len(scored)
    ok = sum(s.right for s in scored)
    share = ok / n if n else 1.0
    print(f"\n{title}: {ok}/{n} right ({100 * share:.1f}%)")
    kinds: Counter[str] = Counter(s.item.kind.split("+")[0] for s in scored)
    good: Counter[str] = Counter(s.item.kind.split("+")[0] for s in scored if s.right)
    print("  by first clause: " + ", ".join(f"{k} {good[k]}/{kinds[k]}" for k in sorted(kinds)))
    have, right, wrong = slot_tally(scored)
    missed = Counter(slot for (slot, _, _), c in wrong.items() for _ in range(c))
    print("  slots right: " + ", ".join(f"{k} {right[k]}/{right[k] + missed[k]}" for k in sorted(have | right)))
    for (slot, want, got), c in wrong.most_common(show):
        print(f"    {c:4d}  {slot}: want {want[:70]}  got {got[:70]}")
    for s in [s for s in scored if not s.right][:show]:
        print(f"  BAD {s.item.where}  {s.item.command}")
        print("      want " + " ".join(map(str, s.item.cds)))
        print("      got  " + (" ".join(map(str, s.got)) or f"({s.problem})"))
    return share


def sweep(language: Language, commands: Sequence[str], passes: int = 3) -> tuple[list[tuple[str, str]], float]:
    """Read every command; (the ones that raised, with the error; commands per second, the
    best of ``passes`` passes: a shared machine's noise only ever slows a pass down)."""
    crashes = []
    for c in commands:
        try:
            language.read(c)
        except Exception as e:  # noqa: BLE001 - a crash is what is counted here
            crashes.append((c, f"{type(e).__name__}: {e}"))
    best = float("inf")
    for _ in range(passes):
        t0 = time.perf_counter()
        for c in commands:
            language.read(c)
        best = min(best, time.perf_counter() - t0)
    return crashes, len(commands) / max(best, 1e-9)


def by_arena(folder: Path) -> dict[str, dict[str, list[Labelled]]]:
    """Every labelled command of the folder's files, by the arena it is said in, then by
    file (each file is one hand's, scored apart)."""
    out: dict[str, dict[str, list[Labelled]]] = {}
    for path in sorted(folder.glob("*.txt")):
        for item in read_labelled(path):
            out.setdefault(item.arena, {}).setdefault(path.stem, []).append(item)
    return out


def arenas(folder: Path | None) -> dict[str, Path]:
    roots = [folder] if folder else [SHARED, OWN]
    return {p.name: p for root in roots if root.is_dir() for p in sorted(root.iterdir()) if p.is_dir()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="virbot eval gpsr", description=__doc__.split("\n")[0])
    ap.add_argument("--count", type=int, default=1000, help="generated commands per arena and seed")
    ap.add_argument("--show", type=int, default=0, help="print this many failures and confusions of dev")
    ap.add_argument("--show-test", type=int, default=0, help="the same for the test split (not for tuning)")
    ap.add_argument("--arenas", type=Path, help="a folder of arena folders (default: ../shared and the project's own)")
    ap.add_argument("--sweep", type=int, default=SWEEP, help="generated commands per arena for the crash count")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the tables' figures into this PNG")
    args = ap.parse_args(argv)
    missed: list[str] = []
    groups: list[FigureGroup] = []
    tests, devs = by_arena(TEST), by_arena(DEV)
    with tempfile.TemporaryDirectory() as tmp:
        for name, folder in arenas(args.arenas).items():
            import_arena(folder, Path(tmp) / name)
            language = load_language(Path(tmp) / name)
            arena = read_arena(folder)
            shares: list[Bar] = []
            rates: list[Bar] = []
            for split, seed in (("dev", 1), ("fresh seed", 2)):
                items = [Labelled(i.command, i.cds, i.kind, name, f"seed {seed} #{k}")
                         for k, i in enumerate(generate(arena, seed, args.count))]
                t0 = time.perf_counter()
                scored = score(language, items)
                rate = len(items) / (time.perf_counter() - t0)
                share = report(f"{name} {split} (generated, seed {seed}; {rate:,.0f} commands/s)", scored,
                               args.show if split == "dev" else 0)
                if share < GOAL_GENERATED:
                    missed.append(f"{name} {split} {100 * share:.1f}% < {100 * GOAL_GENERATED:.0f}%")
                shares.append(Bar(f"generated, seed {seed} ({split.split()[0]})", 100 * share, "%",
                                  100 * GOAL_GENERATED, text=f"{100 * share:.1f}%"))
                rates.append(Bar(f"seed {seed} ({split.split()[0]}), scored", rate, " /s", text=f"{rate:,.0f} /s"))
            commands = [i.command for i in generate(arena, 3, args.sweep)]
            crashes, rate = sweep(language, commands) if commands else ([], 0.0)
            words = sum(len(c.split()) for c in commands) / max(len(commands), 1)
            print(f"\n{name} sweep: {args.sweep:,} generated commands (seed 3, {words:.1f} words each), "
                  f"{len(crashes)} crashes, {rate:,.0f} commands/s (best of 3 passes, one process)")
            for command, error in crashes[:5]:
                print(f"    CRASH {command!r}: {error}")
            if crashes:
                missed.append(f"{name}: {len(crashes)} crashes")
            if rate < GOAL_RATE:
                missed.append(f"{name} {rate:,.0f} commands/s < {GOAL_RATE:,.0f}")
            rates.append(Bar(f"sweep ({len(crashes)} crashes)", rate, " /s", GOAL_RATE,
                             ok=rate >= GOAL_RATE and not crashes, text=f"{rate:,.0f} /s"))
            if name in devs:
                hands = {hand: score(language, items) for hand, items in devs[name].items()}
                share = report(f"{name} dev paraphrases (hand-written)", [s for v in hands.values() for s in v],
                               args.show)
                print("  by hand: " + ", ".join(f"{hand} {sum(s.right for s in v)}/{len(v)}"
                                                for hand, v in hands.items()))
                if share < GOAL_TEST:
                    missed.append(f"{name} dev paraphrases {100 * share:.1f}% < {100 * GOAL_TEST:.0f}%")
                shares.append(Bar("dev paraphrases", 100 * share, "%", 100 * GOAL_TEST,
                                  text=f"{100 * share:.1f}%"))
            for hand, items in tests.get(name, {}).items():
                share = report(f"{name} test {hand} (hand-written, frozen)", score(language, items), args.show_test)
                if share < GOAL_TEST:
                    missed.append(f"{name} test {hand} {100 * share:.1f}% < {100 * GOAL_TEST:.0f}%")
                shares.append(Bar(f"test {hand}", 100 * share, "%", 100 * GOAL_TEST,
                                  text=f"{100 * share:.1f}%"))
            groups += [FigureGroup(f"{name}: commands right (test: hand-written, frozen)", shares),
                       FigureGroup(f"{name}: commands read per second", rates)]
    print("\ngoals: " + ("all met" if not missed else "MISSED: " + "; ".join(missed)))
    if args.plot:
        drawn = figures("GPSR commands scored slot by slot, per arena", groups, args.plot, columns=2,
                        subtitle=f"{args.count:,} generated commands per arena and seed; "
                                 f"{args.sweep:,} in the crash sweep")
        print(f"plot: {drawn}")
    return 1 if missed else 0


if __name__ == "__main__":
    try:
        raise SystemExit(main())
    except VirbotError as e:  # a broken arena or labelled file: one line, as virbot says it
        print(f"gpsr_eval: {e}", file=sys.stderr)
        raise SystemExit(2) from None
