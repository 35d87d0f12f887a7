"""Behaviour pinned byte for byte: the event streams of every bundled trajectory, the demo's
events and answers, and 30 `virbot say` commands, compared against stored outputs.

    python tools/golden.py            # compare; exit 1 and name each difference
    python tools/golden.py --update   # store the current outputs as the expected ones

The commands run in one process through the `virbot` console entry point (whatever module
it names), one after another, so a run also shows that no command leaves state behind for
the next. Refactors must keep every output; a change of behaviour updates them in its own
commit, saying why.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import io
import sys
import tempfile
from collections.abc import Callable
from importlib.metadata import entry_points
from pathlib import Path

EXPECTED = Path(__file__).resolve().parent.parent / "tests" / "golden"

TRAJECTORIES = ("breakfast-mother", "newspaper-father", "put-that-there", "questions-father")

SAY = [
    "Robot, go to the kitchen",
    "Please Robot, go to the kitchen now, as fast as you can",
    "Robot, give the newspaper to the Father",
    "robot bring me the milk",
    "robot bring the bread to the dining table",
    "robot bring me the keys",
    "bring the book to the father",
    "robot take the mail to the father",
    "robot go to the bedroom",
    "go to the living room",
    "robot go to the sofa",
    "robot bring me a glass",
    "put the milk on the kitchen table",
    "robot open the fridge",
    "robot bring me that",
    "robot put it there",
    "where is the newspaper",
    "who has the milk",
    "what is the mother doing",
    "robot bring me the pizza",
    "give the milk to John",
    "robot bring the remote to the mother",
    "robot take the plate to the kitchen",
    "robot bring me the eggs and then go to the bedroom",
    "robot go to the fridge and bring me the juice",
    "tell the father breakfast is ready",
    "robot find the keys",
    "robot bring me the coffee",
    "please robot bring me the newspaper please",
    "robot robot bring bring me the bread",
]
"""Commands and questions across the verb lexicon, fusion (that, there), compounds and
refusals: what a refactor could change without a unit test noticing."""


def _virbot() -> Callable[[list[str]], int]:
    """The function behind the `virbot` command, in process."""
    (ep,) = entry_points(group="console_scripts", name="virbot")
    module = __import__(ep.module, fromlist=["main"])
    return module.main


def _run(main: Callable[[list[str]], int], argv: list[str]) -> str:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else 1
    return f"$ virbot {' '.join(argv)}\nexit {code}\n{out.getvalue()}"


def outputs() -> dict[str, str]:
    """Every pinned output, by the file it is stored in."""
    main = _virbot()
    got: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in TRAJECTORIES:
            events = Path(tmp) / f"{name}.jsonl"
            text = _run(main, ["replay", name, "--events", str(events)])
            got[f"replay-{name}.txt"] = text.replace(str(events), "EVENTS") + events.read_text()
        demo = Path(tmp) / "demo"
        text = _run(main, ["demo", "--out", str(demo), "--every", "1000"])
        got["demo.txt"] = text.replace(str(demo), "OUT") + (demo / "events.jsonl").read_text()
        for i, command in enumerate(SAY, 1):
            got[f"say-{i:02}.txt"] = _run(main, ["say", command])
    return got


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--update", action="store_true", help="store the current outputs as expected")
    args = ap.parse_args(argv)
    got = outputs()
    if args.update:
        EXPECTED.mkdir(parents=True, exist_ok=True)
        for name, text in got.items():
            (EXPECTED / name).write_text(text)
        print(f"stored {len(got)} outputs in {EXPECTED}")
        return 0
    differ = 0
    for name, text in got.items():
        path = EXPECTED / name
        want = path.read_text() if path.exists() else ""
        if text != want:
            differ += 1
            diff = difflib.unified_diff(want.splitlines(), text.splitlines(), f"expected/{name}", f"now/{name}",
                                        lineterm="", n=1)
            print("\n".join(list(diff)[:12]))
    print(f"{len(got) - differ} of {len(got)} outputs byte-identical to {EXPECTED}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
