"""Context for speech: how often the N-best list is read right, with and without a script.

Each line of data/context_nbest.txt is one utterance: the active script (or `none`), the
speaker, the CDs meant (or `repeat`: what was said is not in the list, so asking is right) and
the recogniser's N-best list, best first, with acoustically plausible confusions (mail/milk,
cup/cap, knife/wife...). The lines were written from what people say and what recognisers
hear, before the system was run on them. Three ways of reading a list are scored:

- first: hypothesis 1 taken literally (`Language.read`; a reading that makes no sense gives
  nothing to act on, which counts as asking to repeat);
- no context: `Language.choose`, the first hypothesis that makes sense in the house;
- context: `Language.choose` with the script's `context_for` (for `none` lines the same as no
  context, as `virbot understand` without `--context`).

An utterance is right when the CDs chosen equal the CDs meant (in order; NIL slots do not
count), or when the robot asks to repeat on a `repeat` line. `--cli` runs every line through
`virbot understand [--context SCRIPT] --speaker S HYP...` in-process instead, which must
give the same figures; `--commands` prints those command lines (for a held-out set);
`--misses` lists the utterances each way gets wrong.

    .venv/bin/python benchmarks/context.py [--data FILE] [--misses] [--cli] [--commands] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import shlex
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from virbot_vr.core.cd import CD, parse, parse_all
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import png_path
from virbot_vr.language.understanding import Language, load_language
from virbot_vr.mind.scripts import context_for
from virbot_vr.viewer.plots import Bar, FigureGroup, figures

DATA = Path(__file__).resolve().parent / "data" / "context_nbest.txt"
NO_SCRIPT = "none"
WAYS = ("first", "no context", "context")


@dataclass(frozen=True)
class Case:
    """One utterance of the data file."""

    line: int
    script: str
    """The active script's name, or ``none``."""
    speaker: str
    meant: tuple[CD, ...] | None
    """The CDs the speaker meant; None: not in the list, asking to repeat is right."""
    hypotheses: tuple[str, ...]


@dataclass(frozen=True)
class Outcome:
    case: Case
    got: dict[str, tuple[CD, ...]]
    """Way -> the CDs it gives (the repeat request when it asks)."""
    asked: dict[str, bool]

    def right(self, way: str) -> bool:
        if self.case.meant is None:
            return self.asked[way]
        return not self.asked[way] and self.got[way] == self.case.meant


def load_cases(path: Path = DATA) -> list[Case]:
    """The utterances of a data file; a malformed line is a VirbotError naming file:line."""
    cases = []
    for n, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        fields = [f.strip() for f in raw.split("|")]
        if len(fields) < 4 or not all(fields):
            raise VirbotError("expected `script | speaker | CDs or repeat | hypothesis | ...`", str(path), n)
        script, speaker, meant, *hyps = fields
        cds = None if meant == "repeat" else tuple(parse_all(meant, f"{path}:{n}"))
        if cds == ():
            raise VirbotError("no intended CD (write `repeat` if nothing in the list is right)", str(path), n)
        cases.append(Case(n, script, speaker, cds, tuple(hyps)))
    return cases


class Reader:
    """The three ways of reading an N-best list, on one language (contexts built once)."""

    def __init__(self, language: Language) -> None:
        self.language = language
        self._contexts: dict[str, object] = {}

    def context(self, script: str):
        if script == NO_SCRIPT:
            return None
        if script not in self._contexts:
            self._contexts[script] = context_for(script, self.language)
        return self._contexts[script]

    def outcome(self, case: Case) -> Outcome:
        lang = self.language
        first = lang.read(case.hypotheses[0], case.speaker)
        plain = lang.choose(case.hypotheses, case.speaker)
        ctx = self.context(case.script)
        scripted = plain if ctx is None else lang.choose(case.hypotheses, case.speaker, ctx)
        repeat = (lang.repeat_request(case.speaker),)
        got = {"first": first.cds if first.ok else repeat, "no context": plain.cds, "context": scripted.cds}
        asked = {"first": not first.ok, "no context": plain.chosen is None, "context": scripted.chosen is None}
        return Outcome(case, got, asked)


def cli_outcome(case: Case) -> Outcome:
    """The same utterance through ``virbot understand`` (in-process): the context way only."""
    from virbot_vr.cli import main as virbot

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = virbot(cli_args(case))
    if status not in (0, 1):
        raise SystemExit(f"virbot understand exited {status} on line {case.line}: {shlex.join(cli_args(case))}")
    cds = tuple(parse(line) for line in out.getvalue().splitlines() if line.strip())
    return Outcome(case, {"context": cds}, {"context": status == 1})


def cli_args(case: Case) -> list[str]:
    context = [] if case.script == NO_SCRIPT else ["--context", case.script]
    return ["understand", *context, "--speaker", case.speaker, *case.hypotheses]


def tally(outcomes: Sequence[Outcome], ways: Sequence[str] = WAYS) -> dict[str, dict[str, int]]:
    """Group (a script name or "overall") -> counts: n, and per way right and asked."""
    groups: dict[str, dict[str, int]] = {}
    for o in outcomes:
        for g in (o.case.script, "overall"):
            row = groups.setdefault(g, {"n": 0, **{f"{w} right": 0 for w in ways},
                                        **{f"{w} asked": 0 for w in ways}})
            row["n"] += 1
            for w in ways:
                row[f"{w} right"] += o.right(w)
                row[f"{w} asked"] += o.asked[w]
    return dict(sorted(groups.items(), key=lambda kv: (kv[0] == "overall", kv[0] == NO_SCRIPT, kv[0])))


def run(path: Path = DATA, language: Language | None = None) -> list[Outcome]:
    reader = Reader(language or load_language())
    return [reader.outcome(c) for c in load_cases(path)]


def _share(right: int, n: int) -> str:
    return f"{right:3d}/{n:<3d} {100 * right / n:3.0f}%"


def print_table(groups: dict[str, dict[str, int]], ways: Sequence[str] = WAYS) -> None:
    head = f"{'context':22s} " + " ".join(f"{w + ' right':>13s}" for w in ways) + "   " + \
        " ".join(f"{'asked (' + w + ')':>18s}" for w in ways[1:] or ways)
    print(head)
    for name, row in groups.items():
        n = row["n"]
        print(f"{name:22s} " + " ".join(f"{_share(row[f'{w} right'], n):>13s}" for w in ways) + "   "
              + " ".join(f"{_share(row[f'{w} asked'], n):>18s}" for w in ways[1:] or ways))


def _bar(label: str, right: int, n: int) -> Bar:
    return Bar(label, 100 * right / n, "%", text=" ".join(_share(right, n).split()))


def plot(groups: dict[str, dict[str, int]], ways: Sequence[str], out: Path, data: str) -> Path:
    """The table's figures as bars: a block for each context, each way's share right and asked."""
    asked = ways[1:] or ways
    blocks = [FigureGroup(f"{name} ({row['n']} utterances)",
                          [_bar(f"{w} right", row[f"{w} right"], row["n"]) for w in ways]
                          + [_bar(f"asked ({w})", row[f"{w} asked"], row["n"]) for w in asked])
              for name, row in groups.items()]
    return figures("context for speech: N-best lists read right", blocks, out, columns=2, subtitle=f"from {data}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", type=Path, default=DATA, help="the N-best file (default: %(default)s)")
    ap.add_argument("--misses", action="store_true", help="list the utterances each way gets wrong")
    ap.add_argument("--cli", action="store_true", help="score the context way through `virbot understand`")
    ap.add_argument("--commands", action="store_true", help="print the `virbot understand` line of each utterance")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table's figures into this PNG")
    args = ap.parse_args(argv)
    cases = load_cases(args.data)
    if args.commands:
        for c in cases:
            print("virbot " + shlex.join(cli_args(c)))
        return 0
    if args.cli:
        outcomes = [cli_outcome(c) for c in cases]
        ways: Sequence[str] = ("context",)
    else:
        outcomes = run(args.data)
        ways = WAYS
    repeats = sum(c.meant is None for c in cases)
    print(f"context benchmark: {len(cases)} N-best lists from {args.data.name} "
          f"({repeats} where the words said are not in the list, so asking to repeat is right)"
          + ("; through `virbot understand`" if args.cli else ""))
    groups = tally(outcomes, ways)
    print_table(groups, ways)
    if args.plot:
        print(f"plot: {plot(groups, ways, args.plot, args.data.name)}")
    if args.misses:
        for w in ways:
            wrong = [o for o in outcomes if not o.right(w)]
            print(f"\n{w}: {len(wrong)} wrong")
            for o in wrong:
                meant = "repeat" if o.case.meant is None else " ".join(map(str, o.case.meant))
                got = "asks to repeat" if o.asked[w] else " ".join(map(str, o.got[w]))
                print(f"  line {o.case.line} [{o.case.script}] {' | '.join(o.case.hypotheses)}\n"
                      f"      meant {meant}\n      got   {got}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
