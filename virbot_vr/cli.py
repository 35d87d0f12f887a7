"""The ``virbot`` command. Argument parsing lives here, the work elsewhere, so tests call
``main([...])`` in-process. User mistakes (VirbotError) print one line and exit 2."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from .errors import VirbotError

Command = Callable[[argparse.Namespace], int]


def _understand(args: argparse.Namespace) -> int:
    from .language import load_language

    raise NotImplementedError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="virbot", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("understand", help="spoken or typed command(s) to CDs")
    p.add_argument("hypotheses", nargs="+", metavar="HYPOTHESIS",
                   help="the N-best list of one utterance, best first")
    p.add_argument("--speaker", default="user", help="who speaks (me = this person)")
    p.add_argument("--json", action="store_true", help="one JSON object per CD")
    p.set_defaults(func=_understand)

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
