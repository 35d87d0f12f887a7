"""The ``virbot`` command. Argument parsing lives here, the work elsewhere, so tests call
``main([...])`` in-process. User mistakes (VirbotError) print one line and exit 2."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from .errors import VirbotError

Command = Callable[[argparse.Namespace], int]


def _understand(args: argparse.Namespace) -> int:
    from .language import load_language

    language = load_language(args.scene)
    context = None
    if args.context:
        from .scripts import context_for

        context = context_for(args.context, language)
    choice = language.choose(args.hypotheses, args.speaker, context)
    if args.explain:
        for reading, verdict in zip(choice.readings, choice.verdicts):
            ignored = f" (ignored: {' '.join(reading.ignored)})" if reading.ignored else ""
            print(f"# {reading.hypothesis!r}: {verdict}{ignored}")
    for cd in choice.cds:
        print(json.dumps(cd.to_json()) if args.json else cd)
    return 0 if choice.chosen else 1


def _demo(args: argparse.Namespace) -> int:
    """The main job: the paper's sentences through the system (the breakfast replay later)."""
    from .files import scene_dir, read_text
    from .language import load_language

    language = load_language()
    for line in read_text(scene_dir() / "paper-sentences.txt").splitlines():
        if line.strip() and not line.startswith("#"):
            nbest = [h.strip() for h in line.split("|")]
            choice = language.choose(nbest, args.speaker)
            print(f"{' | '.join(nbest)}")
            for cd in choice.cds:
                print(f"    {cd}")
    return 0


def _check(args: argparse.Namespace) -> int:
    from .check import check_all

    problems, checked = check_all()
    for p in problems:
        print(p, file=sys.stderr)
    print(f"checked {checked} data files: {len(problems) or 'no'} problem{'s' * (len(problems) != 1)}")
    return 1 if problems else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="virbot", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("understand", help="spoken or typed command(s) to CDs")
    p.add_argument("hypotheses", nargs="+", metavar="HYPOTHESIS",
                   help="the N-best list of one utterance, best first")
    p.add_argument("--speaker", default="user", help="who speaks (me = this person)")
    p.add_argument("--json", action="store_true", help="one JSON object per CD")
    p.add_argument("--explain", action="store_true", help="say why each hypothesis was kept or rejected")
    p.add_argument("--context", metavar="SCRIPT", help="read the N-best list in this script's context")
    p.add_argument("--scene", default="kitchen", help=argparse.SUPPRESS)
    p.set_defaults(func=_understand)

    p = sub.add_parser("demo", help="the main job: the paper's examples end to end")
    p.add_argument("--speaker", default="mother", help=argparse.SUPPRESS)
    p.set_defaults(func=_demo)

    p = sub.add_parser("check", help="validate every data file (errors as file:line)")
    p.set_defaults(func=_check)

    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except VirbotError as e:
        print(f"virbot: {e}", file=sys.stderr)
        return 2


def entry() -> None:
    sys.exit(main())
