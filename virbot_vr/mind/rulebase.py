"""Rule bases: CLIPS rule files behind a sandbox and a watchdog, with facts in and facts out.

Rule files are code from wherever the user got them. The engine runs in a child process
(:mod:`virbot_vr.mind.clips_engine`, the only module that imports clips) whose function table
holds only computation, facts, control and printout, so no rule file can reach the shell or
the file system however it names a function. The child runs under limits: CPU seconds per
request, an address-space cap, and a nesting depth checked before the text reaches the
parser. Whatever a rule does (loop for ever, recurse without end, eat memory, crash the C
engine), the program gets one VirbotError naming the rule files and goes on to exit cleanly:
the events written so far stay. Python exceptions inside a function a rule calls (which
CLIPS swallows) become one VirbotError too.

Cost: one pipe round trip per run, facts or call; asserted facts and resets wait and travel
with the next request.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import weakref
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

from ..core.errors import VirbotError
from ..core.files import display, read_text


@dataclass(frozen=True)
class Limits:
    """What one rule base may use; any more is a mistake in a rule file, not a plan."""

    seconds: float = 1.0
    """Engine CPU seconds for one request (a file loaded, one run, one call), plus
    :data:`PER_QUEUED` for each fact or reset it carries, and :data:`WALL` times that in wall
    time. A plan step's run takes under 0.06 s even in a 10,000-place house; a loop that
    never ends is stopped here."""
    memory: int = 1 << 30
    """Address space of the engine process, in bytes: the 10,000-place house needs 35 MB."""
    nesting: int = 200
    """Parentheses deep: the project's rules nest 9 deep; CLIPS's parser recurses per level
    and overflows its C stack near 30,000, killing the process."""


WALL = 2.5
"""Wall time per request, in CPU budgets: on a loaded machine CPU time lags."""

PER_QUEUED = 0.25e-3
"""Budget for each queued fact or reset a request carries: asserting costs about 80 us a fact
(a plan's first step in the 10,000-place house carries 12,006 and takes 0.95 s)."""

MAX_FIRINGS = 100_000
"""Far more than any plan takes (a command fires a handful of rules a run: 6 for "give the newspaper to the father")."""


class RuleBase:
    """One sandboxed CLIPS environment holding rule files."""

    def __init__(self, files: Iterable[Path], functions: Mapping[str, Callable[..., Any]] | None = None,
                 limits: Limits = Limits()) -> None:
        """``functions``: Python functions the rules may call by these names."""
        self.limits = limits
        self._functions = dict(functions or {})
        self._errors: list[str] = []
        self._pending: list[tuple[str, tuple[Any, ...]]] = []
        self._templates: frozenset[str] | None = None
        self.sources: list[str] = []
        self._texts: dict[str, str] = {}
        """Each file's text, to place the engine's refusals in it."""
        self._engine = _Engine(list(self._functions), limits)
        for path in files:
            self.load(path)

    @property
    def where(self) -> str:
        """The rule files, as errors about the whole rule base name them."""
        return ", ".join(self.sources) or "no rule files"

    def load(self, path: Path) -> None:
        text = read_text(path)
        where = display(path)
        _check_nesting(text, where, self.limits.nesting)
        self.sources.append(where)
        self._templates = None
        try:
            self._request("load", str(Path(path).resolve()), where=where)
        except _Refused as e:
            raise self._refusal(str(e), {where: text}) from None
        self._texts[where] = text

    def reset(self) -> None:
        """Back to the files' deffacts alone (sent with the next request)."""
        self._pending.append(("reset", ()))

    def assert_fact(self, template: str, **slots: Any) -> None:
        """Queue a fact (sent with the next request); an unknown template fails now."""
        self.require((template,))
        self._pending.append(("assert", (template, slots)))

    def require(self, templates: Iterable[str]) -> None:
        """Fail now, naming the files, if a deftemplate the code asserts or reads is missing."""
        if self._templates is None:
            self._templates = frozenset(self._request("templates"))
        for name in templates:
            if name not in self._templates:
                raise VirbotError(f"the rule files define no template {name!r}", self.where)

    def run(self, limit: int = MAX_FIRINGS) -> int:
        """Fire rules until none is left; more than ``limit`` firings means a rule that keeps
        firing itself (a mistake in a rule file, not a plan)."""
        fired, waiting = self._request("run", limit)
        return self._fired(fired, waiting, limit)

    def run_and_read(self, templates: Iterable[str], limit: int = MAX_FIRINGS) -> dict[str, list[dict[str, Any]]]:
        """Fire rules, then read every fact of ``templates``: one request, what a step needs."""
        templates = tuple(templates)
        self.require(templates)
        fired, waiting, facts = self._request("run-and-read", limit, templates)
        self._fired(fired, waiting, limit)
        return facts

    def _fired(self, fired: int, waiting: bool, limit: int = MAX_FIRINGS) -> int:
        if fired >= limit and waiting:
            self._errors.clear()
            raise VirbotError(f"the rules fired {limit} times and would go on: does a rule keep firing itself?",
                              self.where)
        if self._errors:
            errors, self._errors = self._errors, []
            raise VirbotError("; ".join(errors))
        return fired

    def call(self, function: str, *args: Any) -> Any:
        """Call a function the rule files define (deffunction), with Python values."""
        return self._request("call", function, args)

    def queue_call(self, function: str, *args: Any) -> None:
        """Call a deffunction for its effect, with the next request."""
        self._pending.append(("call", (function, args)))

    def facts(self, template: str) -> list[dict[str, Any]]:
        """Every fact of a template, as {slot: value} (symbols as str, multislots as tuples)."""
        self.require((template,))
        return self._request("facts", template)

    def _request(self, op: str, *args: Any, where: str | None = None) -> Any:
        pending, self._pending = self._pending, []
        try:
            return self._engine.request(pending, op, args, self._call)
        except _Refused as e:
            if op == "load":
                raise
            raise self._refusal(str(e), self._texts) from None
        except _Stopped as e:
            raise VirbotError(str(e), where or self.where) from None

    def _call(self, name: str, args: tuple[Any, ...]) -> Any:
        """A rule calling one of the program's functions. CLIPS would swallow an exception:
        keep it to raise after the run."""
        fn = self._functions[name]
        try:
            return fn(*args)
        except VirbotError as e:
            self._errors.append(str(e))
        except Exception as e:  # a bug in a registered function: re-raised after run()
            self._errors.append(f"{getattr(fn, '__name__', name)}: {type(e).__name__}: {e}")
        return "error"

    def _refusal(self, message: str, sources: Mapping[str, str]) -> VirbotError:
        """The engine's refusal, placed in the file it is about; a function the sandbox removed
        named as such (called directly, or by name through sort or funcall)."""
        missing = re.search(r"Missing function declaration for '([^']+)'", message)
        by_name = re.search(r"Function '(sort|funcall)' expected argument #1 to be of type function name", message)
        removed = self._engine.removed() if missing or by_name else frozenset()
        for where, text in sources.items():
            code = _strip(text)
            name = missing.group(1) if missing else None
            if by_name:
                name = next((m.group(1) for m in re.finditer(rf"\(\s*{by_name.group(1)}\s+([^\s()\";]+)", code)
                             if m.group(1) in removed), None)
            if name in removed:
                line, column = _locate(code, name)
                return VirbotError(f"rule files may not call {name!r}: only computation, facts, control and "
                                   "printout (it could reach outside the simulation)", where, line, column)
        if len(sources) == 1:
            where, text = next(iter(sources.items()))
            return VirbotError(_clips_message(message), where, _error_line(text, message))
        return VirbotError(_clips_message(message), self.where)


class _Refused(Exception):
    """The engine refused a request (a CLIPS error); the message is CLIPS's."""


class _Stopped(Exception):
    """The engine process is gone: stopped by the watchdog, or crashed."""


class _Engine:
    """The child process and its watchdog."""

    def __init__(self, functions: list[str], limits: Limits) -> None:
        self.limits = limits
        requests_r, requests_w = os.pipe()
        answers_r, answers_w = os.pipe()
        self._stderr = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            # The engine's file alone, isolated (-I): the child imports clips and nothing of the
            # program (no SAPIEN, no package __init__), and starts in ~80 ms.
            [sys.executable, "-I", str(Path(__file__).with_name("clips_engine.py")), str(requests_r), str(answers_w),
             str(limits.memory), *functions],
            pass_fds=(requests_r, answers_w), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=self._stderr, start_new_session=True)  # a new session: the terminal's Ctrl-C is ours
        os.close(requests_r)
        os.close(answers_w)
        self.requests = Connection(requests_w, readable=False)
        self.answers = Connection(answers_r, writable=False)
        self.dead: str | None = None
        self.sent = 0
        """Requests so far (for the benchmark of what the boundary costs)."""
        self._removed: frozenset[str] | None = None
        self._finalizer = weakref.finalize(self, _stop, self.proc, self.requests, self.answers, self._stderr)

    def removed(self) -> frozenset[str]:
        """The engine functions the sandbox took out (for messages about them)."""
        if self._removed is None:
            try:
                self._removed = frozenset(self.request([], "removed", (), lambda *a: None))
            except _Stopped:
                return frozenset()
        return self._removed

    def request(self, pending: list[tuple[str, tuple[Any, ...]]], op: str, args: tuple[Any, ...],
                call: Callable[[str, tuple[Any, ...]], Any]) -> Any:
        if self.dead:
            raise _Stopped(f"the rule engine stopped earlier ({self.dead})")
        self.sent += 1
        try:
            self.requests.send((pending, op, args))
            return self._answer(call, self.limits.seconds + PER_QUEUED * len(pending))
        except (_Refused, _Stopped):
            raise
        except (BrokenPipeError, EOFError, ConnectionResetError):
            self._died()
        except BaseException:  # Ctrl-C, or a bug of ours: the engine is mid-request, useless now
            self.dead = "interrupted"
            self._finalizer()
            raise

    def _answer(self, call: Callable[[str, tuple[Any, ...]], Any], budget: float) -> Any:
        used: float | None = None  # read from /proc only once an answer is slow in coming
        wall = time.monotonic() + WALL * budget
        while True:
            if self.answers.poll(0.05):
                kind, *rest = self.answers.recv()
                if kind == "ok":
                    return rest[0]
                if kind == "error":
                    raise _Refused(rest[0])
                if kind == "call":
                    self.requests.send(("ret", call(*rest)))
                    continue
                if kind == "memory":
                    self._died()
            elif self.proc.poll() is not None:
                self._died()
            elif used is None:
                used = _cpu_seconds(self.proc.pid)
            elif _cpu_seconds(self.proc.pid) - used > budget or time.monotonic() > wall:
                self.dead = f"the rules ran for more than {budget:.2g} s: a loop that never ends?"
                self._finalizer()
                raise _Stopped(self.dead)

    def _died(self) -> None:
        """Say why the process ended, as well as it can be known."""
        code = self.proc.wait()
        self._stderr.seek(0)
        said = self._stderr.read().decode(errors="replace")
        if "Out of memory" in said or "MemoryError" in said or code == 3:
            why = f"the rules used more than {self.limits.memory >> 20} MB of memory"
        elif code < 0:
            name = signal.Signals(-code).name
            why = f"the rules crashed the engine ({name}: a recursion without end?)" if name == "SIGSEGV" \
                else f"the rule engine was killed ({name})"
        else:
            last = said.strip().splitlines()[-1:] or [f"exit status {code}"]
            why = f"the rule engine stopped: {last[0]}"
        self.dead = why
        self._finalizer()
        raise _Stopped(why)


def _stop(proc: subprocess.Popen[bytes], *closing: Any) -> None:
    for c in closing:
        c.close()
    if proc.poll() is None:
        proc.kill()
    proc.wait()


_TICKS = os.sysconf("SC_CLK_TCK")


def _cpu_seconds(pid: int) -> float:
    """User and system CPU time of a process, from /proc (0 once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return 0.0
    return (int(fields[11]) + int(fields[12])) / _TICKS


def _check_nesting(text: str, where: str, limit: int) -> None:
    depth = 0
    for i, ch in enumerate(_strip(text)):
        if ch == "(":
            depth += 1
            if depth > limit:
                line = text.count("\n", 0, i) + 1
                raise VirbotError(f"parentheses nested more than {limit} deep", where, line,
                                  i - text.rfind("\n", 0, i))
        elif ch == ")":
            depth = max(0, depth - 1)


def _locate(code: str, name: str) -> tuple[int | None, int | None]:
    """Line and column of the first place ``name`` is called or named as a function."""
    m = re.search(rf"(?<![^\s()]){re.escape(name)}(?![^\s()\";])", code)
    if not m:
        return None, None
    start = code.rfind("\n", 0, m.start()) + 1
    return code.count("\n", 0, m.start()) + 1, m.start() - start + 1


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


def _clips_message(text: str) -> str:
    """The first sentence CLIPS says about the error, without its file and line."""
    text = " ".join(text.split())
    text = re.sub(r"\S+, Line \d+: ", "", text).split(" ERROR:")[0]
    return f"CLIPS: {text}" if text else "CLIPS could not load the file"


def _error_line(text: str, message: str) -> int | None:
    """CLIPS says "file, Line N" or names the construct it choked on; point at its line."""
    at = re.search(r", Line (\d+):", message)
    if at:
        return int(at.group(1))
    m = re.search(r"(defrule|deftemplate|deffacts|deffunction|defglobal)\s*:?\s*(?:MAIN\s+)?([^\s()]+)", message)
    if m:
        for i, line in enumerate(text.splitlines(), 1):
            if re.search(rf"\({m.group(1)}\s+{re.escape(m.group(2))}(?![^\s()])", line):
                return i
    return None
