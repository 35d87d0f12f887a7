"""The CLIPS engine (through clipspy): the only module that imports clips.

Rule files are code: CLIPS can run shell commands (``system``) and touch files (``open``,
``remove``, ``load``...). The loader lets a rule file call only the engine functions of
:data:`ALLOWED` (computation, facts, control, printout), refusing any other with its file and
line, so a shared rule file cannot reach outside the simulation; and a run that never stops
(a rule firing itself again and again) ends with an error. Engine errors, including a Python
exception inside a function a rule calls (which CLIPS swallows), become one VirbotError.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import clips

from .errors import VirbotError
from .files import display, read_text

ALLOWED = frozenset("""
    != * ** + - / < <= <> = > >= abs acos acosh acot acoth acsc acsch asec asech asin asinh atan atan2 atanh
    cos cosh cot coth csc csch deg-grad deg-rad div exp float grad-deg integer log log10 max min mod pi
    rad-deg random round sec sech sin sinh sqrt tan tanh
    and or not eq neq evenp oddp floatp integerp lexemep multifieldp numberp stringp symbolp pointerp type
    fact-addressp fact-existp any-factp
    str-cat sym-cat str-compare str-index str-length str-byte-length str-replace sub-string upcase lowcase
    string-to-field
    create$ delete$ delete-member$ explode$ implode$ first$ rest$ nth$ length$ member$ insert$ replace$
    replace-member$ subseq$ subsetp union$ intersection$ difference$ expand$ sort
    assert retract modify duplicate fact-slot-value fact-slot-names fact-index fact-relation find-fact
    find-all-facts do-for-fact do-for-all-facts delayed-do-for-all-facts
    bind if while loop-for-count foreach progn progn$ switch return break halt
    printout print println gensym gensym* time timetag focus pop-focus get-focus options
""".split())
"""The engine's own functions a rule file may call: computation, facts, control and printout
(to the engine's router, which the rule base captures). Every other one is refused: the shell
(``system``), files (``open``, ``with-open-file``, ``bsave-facts``, ``chdir``...), loading code
(``load``, ``build``, ``eval``), calling functions by name (``funcall``,
``call-specific-method``) and the debugger. An allow-list, because a deny-list keeps missing
one. The functions a program gives the rule base (``functions=``) are its own and allowed."""


@lru_cache(maxsize=1)
def _engine_functions() -> frozenset[str]:
    """Every function CLIPS itself defines."""
    return frozenset(str(f) for f in clips.Environment().eval("(get-function-list)"))


_CALL = re.compile(r"\(\s*([^\s()\";]+)")


def check_rules(text: str, source: str) -> None:
    """Refuse rule text that calls a forbidden function (outside strings and comments; CLIPS
    allows a newline between the parenthesis and the name, and strings over several lines)."""
    code = _strip(text)
    engine = _engine_functions()
    for m in _CALL.finditer(code):
        name = m.group(1)
        if name in engine and name not in ALLOWED:
            start = code.rfind("\n", 0, m.start(1)) + 1
            raise VirbotError(f"rule files may not call {name!r}: only computation, facts and printout "
                              "(it could reach outside the simulation)",
                              source, code.count("\n", 0, m.start(1)) + 1, m.start(1) - start + 1)


def _strip(text: str) -> str:
    """The text with its strings and ; comments blanked out (newlines kept, so lines and
    columns stay where they were)."""
    out, in_string, in_comment, escaped = [], False, False, False
    for ch in text:
        if ch == "\n":
            in_comment = False
            out.append(ch)
        elif in_comment:
            out.append(" ")
        elif in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
            out.append(" ")
        elif ch == '"':
            in_string = True
            out.append(" ")
        elif ch == ";":
            in_comment = True
            out.append(" ")
        else:
            out.append(ch)
    return "".join(out)


class _Captured(clips.Router):
    """Keeps what CLIPS prints (errors, warnings, printout) instead of letting it reach the
    terminal; errors reach the user once, as a VirbotError."""

    def __init__(self) -> None:
        super().__init__("virbot-capture", 35)
        self.text: list[str] = []

    def query(self, name: str) -> bool:
        return name in ("stdout", "stderr", "stdwrn", "t")

    def write(self, name: str, message: str) -> None:
        self.text.append(message)
        del self.text[:-200]


MAX_FIRINGS = 100_000
"""Far more than any plan takes (a command fires a handful of rules a run: 6 for "give the newspaper to the father")."""


class RuleBase:
    """One CLIPS environment holding rule files, with facts in and facts out."""

    def __init__(self, files: Iterable[Path], functions: Mapping[str, Callable[..., Any]] | None = None) -> None:
        self.env = clips.Environment()
        self._errors: list[str] = []
        self._templates: dict[str, Any] = {}
        self.printed = _Captured()
        self.env.add_router(self.printed)
        for name, fn in (functions or {}).items():
            self.env.define_function(self._guarded(fn), name=name)
        self.sources: list[str] = []
        for path in files:
            self.load(path)

    def _guarded(self, fn: Callable[..., Any]) -> Callable[..., Any]:
        """Python exceptions inside a rule do not stop CLIPS's run(); keep them to raise after."""
        def call(*args: Any) -> Any:
            try:
                return _value(fn(*args))  # Python strings come back to the rules as symbols
            except VirbotError as e:
                self._errors.append(str(e))
            except Exception as e:  # a bug in a registered function: re-raised after run()
                self._errors.append(f"{fn.__name__}: {type(e).__name__}: {e}")
            return clips.Symbol("error")
        call.__name__ = fn.__name__
        return call

    def load(self, path: Path) -> None:
        text = read_text(path)
        where = display(path)
        check_rules(text, where)
        self.sources.append(where)
        try:
            self.env.load(str(path))
        except clips.CLIPSError as e:
            raise VirbotError(_clips_message(e), where, _error_line(text, str(e))) from None

    @property
    def where(self) -> str:
        """The rule files, as errors about the whole rule base name them."""
        return ", ".join(self.sources) or "no rule files"

    def reset(self) -> None:
        """Back to the files' deffacts alone. (Retracting facts one by one from Python leaves
        CLIPS memory behind at exit; reset does not.)"""
        self.env.reset()

    def assert_fact(self, template: str, **slots: Any) -> None:
        self._template(template).assert_fact(**{k: _value(v) for k, v in slots.items()})

    def require(self, templates: Iterable[str]) -> None:
        """Fail now, naming the files, if a deftemplate the code asserts or reads is missing."""
        for name in templates:
            self._template(name)

    def _template(self, name: str) -> Any:
        """A deftemplate the code relies on; a rule file set without it is the user's mistake."""
        tpl = self._templates.get(name)
        if tpl is None:
            try:
                tpl = self._templates[name] = self.env.find_template(name)
            except LookupError:
                raise VirbotError(f"the rule files define no template {name!r}", self.where) from None
        return tpl

    def run(self, limit: int = MAX_FIRINGS) -> int:
        """Fire rules until none is left; more than ``limit`` firings means a rule that keeps
        firing itself (a mistake in a rule file, not a plan)."""
        fired = self.env.run(limit)
        if fired >= limit and next(iter(self.env.activations()), None) is not None:
            self._errors.clear()
            raise VirbotError(f"the rules fired {limit} times and would go on: does a rule keep firing itself?",
                              self.where)
        if self._errors:
            errors, self._errors = self._errors, []
            raise VirbotError("; ".join(errors))
        return fired

    def call(self, function: str, *args: Any) -> Any:
        """Call a function the rule files define (deffunction), with Python values."""
        return _python(self.env.find_function(function)(*(_value(a) for a in args)))

    def facts(self, template: str) -> list[dict[str, Any]]:
        """Every fact of a template, as {slot: value} (symbols as str, multislots as tuples).
        Iterating the template, not ``env.facts()``: the latter leaks CLIPS memory."""
        return [{k: _python(v) for k, v in dict(fact).items()} for fact in self._template(template).facts()]


def _value(v: Any) -> Any:
    if isinstance(v, str):
        return clips.Symbol(v)
    if isinstance(v, (list, tuple)):
        return tuple(_value(x) for x in v)
    return v


def _python(v: Any) -> Any:
    if isinstance(v, tuple):
        return tuple(_python(x) for x in v)
    if isinstance(v, str):
        return str(v)
    return v


def _clips_message(e: clips.CLIPSError) -> str:
    """The first sentence CLIPS says about the error, without its file and line."""
    text = " ".join(str(e).split())
    text = re.sub(r"\S+, Line \d+: ", "", text).split(" ERROR:")[0]
    return f"CLIPS: {text}" if text else "CLIPS could not load the file"


def _error_line(text: str, message: str) -> int | None:
    """CLIPS says "file, Line N" or names the construct it choked on; point at its line."""
    at = re.search(r", Line (\d+):", message)
    if at:
        return int(at.group(1))
    m = re.search(r"(defrule|deftemplate|deffacts|deffunction)\s*:?\s*([^\s()]+)", message)
    if m:
        for i, line in enumerate(text.splitlines(), 1):
            if re.search(rf"\({m.group(1)}\s+{re.escape(m.group(2))}\b", line):
                return i
    return None
