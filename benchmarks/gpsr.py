"""RoboCup@Home GPSR commands read with the kitchen's lexicon plus the GPSR arena vocabulary.

Category I (2018) is scored against a hand labelling (data/gpsr_cat1_reference.txt, written
from its own conventions before the system was run on the commands): a command is right when
the language module gives exactly the reference's primitive sequence. The other command sets
have no labels, so for them only the share that gives *any* CD sequence is printed, and it
says so: that share is an upper bound on understanding, not a score.

    .venv/bin/python benchmarks/gpsr.py [--gpsr FOLDER] [--show-all] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

from virbot_vr.core.files import png_path, scene_dir
from virbot_vr.core.vocabulary import load_gpsr_vocabulary, load_vocabulary
from virbot_vr.language.lexicon import load_lexicon
from virbot_vr.language.understanding import Language, Reading
from virbot_vr.viewer.plots import Bar, FigureGroup, figures

DATA = Path(__file__).resolve().parent / "data"
GPSR = DATA / "gpsr"
"""A copy of ../shared/benchmarks/gpsr (GPSRCmdGen output, MIT licence), so a clean clone runs."""
REFERENCE = DATA / "gpsr_cat1_reference.txt"
CAT1 = "commands_gpsr2018_cat1.txt"
UNLABELLED = ("commands_gpsr2018_cat2.txt", "commands_gpsr2018_cat3.txt", "commands_gpsr2019.txt",
              "commands_egpsr2019.txt")


@dataclass(frozen=True)
class Outcome:
    command: str
    want: tuple[str, ...]
    reading: Reading

    @property
    def got(self) -> tuple[str, ...]:
        return tuple(cd.primitive for cd in self.reading.cds) if self.reading.ok else ()

    @property
    def right(self) -> bool:
        return self.reading.ok and self.got == self.want

    @property
    def cause(self) -> str:
        """Why it failed, general enough to group failures ("" when right)."""
        if self.right:
            return ""
        if not self.reading.ok:
            problem = self.reading.problem
            return "not understood: " + (problem.split(":")[0] if "needs" in problem else problem)
        return f"gives {' '.join(self.got) or 'nothing'} for {' '.join(self.want)}"


def gpsr_language(folder: Path = GPSR, scene: str = "kitchen") -> Language:
    """The scene's language with the GPSR arena vocabulary merged in as a second lexicon."""
    vocabulary = load_vocabulary(scene_dir(scene) / "vocabulary.toml").merged(load_gpsr_vocabulary(folder))
    return Language(vocabulary, load_lexicon(vocabulary))


def read_reference(path: Path = REFERENCE) -> list[tuple[str, tuple[str, ...]]]:
    rows = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip() and not line.startswith("#"):
            command, _, labels = line.partition("=>")
            rows.append((command.strip(), tuple(labels.split())))
    return rows


def commands(path: Path) -> list[str]:
    return [line.strip() for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def score_cat1(language: Language, folder: Path = GPSR, reference: Path = REFERENCE) -> list[Outcome]:
    """Every Category I command with its reference sequence and what the language made of it."""
    labelled = dict(read_reference(reference))
    said = commands(folder / CAT1)
    missing = [c for c in said if c not in labelled]
    if missing:
        raise SystemExit(f"{reference}: no reference label for {missing[0]!r}")
    return [Outcome(c, labelled[c], language.read(c)) for c in said]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--gpsr", type=Path, default=GPSR, help="folder of the GPSR XML and command files")
    ap.add_argument("--show-all", action="store_true", help="print every Category I command and its CDs")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the figures into this PNG")
    args = ap.parse_args(argv)
    language = gpsr_language(args.gpsr)

    outcomes = score_cat1(language, args.gpsr)
    right = sum(o.right for o in outcomes)
    print(f"GPSR 2018 Category I: {right}/{len(outcomes)} commands give the reference primitive "
          f"sequence ({100 * right / len(outcomes):.0f}%)")
    by_cause: dict[str, list[Outcome]] = defaultdict(list)
    for o in outcomes:
        if not o.right:
            by_cause[o.cause].append(o)
    if by_cause:
        print("\nfailures by cause:")
        for cause, group in sorted(by_cause.items(), key=lambda kv: (-len(kv[1]), kv[0])):
            print(f"  {len(group):3d}  {cause}   e.g. {group[0].command!r}")
    if args.show_all:
        print()
        for o in outcomes:
            mark = "ok " if o.right else "BAD"
            print(f"{mark} {o.command}\n      want {' '.join(o.want)}; got "
                  + (" ".join(str(cd) for cd in o.reading.cds) if o.reading.ok else f"({o.reading.problem})"))

    scored = [Bar("Category I (2018)", 100 * right / len(outcomes), "%",
                  text=f"{right}/{len(outcomes)} {100 * right / len(outcomes):.0f}%")]
    unlabelled: list[Bar] = []
    print("\nunlabelled sets: share of commands giving ANY CD sequence (not a correctness score):")
    for name in UNLABELLED:
        path = args.gpsr / name
        if not path.exists():
            continue
        said = commands(path)
        readings = [language.read(c) for c in said]
        some = sum(r.ok and bool(r.cds) for r in readings)
        problems = Counter(r.problem.split(":")[0] for r in readings if not r.ok)
        top = ", ".join(f"{p} ({n})" for p, n in problems.most_common(2))
        print(f"  {name:28s} {some:3d}/{len(said)} ({100 * some / len(said):.0f}%)"
              + (f"   most common refusals: {top}" if top else ""))
        unlabelled.append(Bar(name.removeprefix("commands_").removesuffix(".txt"), 100 * some / len(said), "%",
                              text=f"{some}/{len(said)} {100 * some / len(said):.0f}%"))
    if args.plot:
        groups = [FigureGroup("right: the reference primitive sequence", scored),
                  FigureGroup("unlabelled: ANY CD sequence (an upper bound, not a score)", unlabelled)]
        print(f"plot: {figures('RoboCup@Home GPSR commands read', groups, args.plot)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
