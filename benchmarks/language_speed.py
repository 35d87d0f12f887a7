"""Sentences understood per second on one core (target: >= 5,000/s).

Reads the phrasing set over and over, timing `Language.read`; the first pass (the lexicon
load) is timed apart. Prints its figures; `main()` is what `virbot eval` calls.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from virbot_vr.core.files import png_path
from virbot_vr.language.understanding import load_language
from virbot_vr.viewer.plots import Bar, FigureGroup, figures

PHRASINGS = Path(__file__).resolve().parent.parent / "tests" / "data" / "phrasings.txt"


def sentences() -> list[str]:
    return [line.split("=>")[0].strip() for line in PHRASINGS.read_text().splitlines()
            if line.strip() and not line.startswith("#")]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="how long to keep reading")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the figures into this PNG")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    language = load_language()
    load_s = time.perf_counter() - t0
    said = sentences()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < args.seconds:
        for s in said:
            language.read(s, "mother")
        n += len(said)
    rate = n / (time.perf_counter() - t0)
    words = sum(len(s.split()) for s in said) / len(said)
    print(f"language: lexicon load {load_s * 1000:.1f} ms; {rate:,.0f} sentences/s "
          f"({1e6 / rate:.1f} us each, {words:.1f} words on average, {len(said)} phrasings); "
          f"target 5,000/s: {'met' if rate >= 5000 else 'MISSED'} ({rate / 5000:.1f}x)")
    if args.plot:
        groups = [FigureGroup("sentences understood per second (one core)",
                              (Bar("Language.read", rate, " /s", 5000, text=f"{rate:,.0f} /s"),)),
                  FigureGroup("the lexicon's load", (Bar("load_language", load_s * 1000, " ms"),))]
        drawn = figures("language speed", groups, args.plot, columns=2,
                        subtitle=f"{len(said)} phrasings, {words:.1f} words on average")
        print(f"plot: {drawn}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
