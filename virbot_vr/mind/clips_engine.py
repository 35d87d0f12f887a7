"""The CLIPS engine (through clipspy), sandboxed: the only module that imports clips.

It runs in a process of its own, started and watched by :mod:`virbot_vr.mind.rulebase`, because
rule files are code and no check of their text can stop all they might do: CLIPS can run
shell commands (``system``), touch files (``open``, ``remove``, ``save-facts``...), load more
code (``load``, ``build``, ``eval``) and call any of these by name (``funcall``, ``sort``). So
the sandbox is built into the engine: before any rule file loads, every engine function not
in :data:`ALLOWED` is removed from the environment's function table, and no way of naming it
(in the text, by ``sort``, ``funcall`` or a symbol built at run time) finds it any more. What
a rule file can still do wrong (loop, recurse without end, eat memory, crash the C engine)
ends this process, not the program: the parent's watchdog turns that into one error.

Protocol, over two pipes: the parent sends ``(op, args)``; the engine answers
``("ok", value)``, ``("error", message)`` or, while rules run, ``("call", name, args)`` for a
Python function the program gave the rule base, which the parent answers ``("ret", value)``.
Values cross as Python values: ``str`` stands for a CLIPS symbol, tuples for multifields.
"""

from __future__ import annotations

import ctypes
import os
import resource
import signal
import sys
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

import clips
from clips._clips import ffi, lib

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
(to the engine's router, which the rule base captures). All others are removed from the
engine: the shell, files, loading code, calling functions by name, the debugger, objects.
An allow-list, because a deny-list keeps missing one. Besides these, the engine keeps its
internal functions (named in parentheses, such as ``(query-fact)``: the parts of
``do-for-fact`` or ``modify``) and ``python-function``, through which a rule calls the
functions the program gives the rule base (and no other)."""


def _release(fact: clips.facts.Fact) -> None:
    """What clipspy's Fact.__del__ should do. clipspy 1.0.6 calls ``ReleaseFact(env, fact)``,
    which takes one argument: the TypeError is swallowed, so every fact Python asserted or read
    stayed retained, and each reset-assert-run cycle got slower (0.7 to 6.6 ms over 5,000)."""
    try:
        lib.ReleaseFact(fact._fact)
    except (AttributeError, TypeError):  # interpreter shutdown
        pass


clips.facts.Fact.__del__ = _release


def _removable(name: str) -> bool:
    return name not in ALLOWED and not name.startswith("(") and name != "python-function"


def engine_functions() -> frozenset[str]:
    """Every function an unsandboxed CLIPS environment defines."""
    return frozenset(str(f) for f in clips.Environment().eval("(get-function-list)"))


def sandboxed() -> tuple[clips.Environment, tuple[str, ...]]:
    """A CLIPS environment without the functions that reach outside it, and their names."""
    env = clips.Environment()
    so = ctypes.CDLL(clips._clips.__file__)
    so.RemoveUDF.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    so.RemoveUDF.restype = ctypes.c_bool
    handle = int(ffi.cast("uintptr_t", env._env))
    removed = tuple(name for name in map(str, env.eval("(get-function-list)")) if _removable(name))
    for name in removed:
        if not so.RemoveUDF(handle, name.encode()):
            raise RuntimeError(f"CLIPS would not remove {name!r}")
    return env, removed


class _Captured(clips.Router):
    """Keeps what CLIPS prints instead of letting it reach the terminal; errors (the engine's
    stderr) apart, so that a load or run that printed one fails."""

    def __init__(self) -> None:
        super().__init__("virbot-capture", 35)
        self.errors: list[str] = []

    def query(self, name: str) -> bool:
        return name in ("stdout", "stderr", "stdwrn", "t")

    def write(self, name: str, message: str) -> None:
        if name == "stderr":
            self.errors.append(message)
            del self.errors[:-50]
            os.write(2, message.encode())  # read by the parent if the engine dies (out of memory)

    def take(self) -> str:
        text, self.errors = " ".join("".join(self.errors).split()), []
        return text


class _Engine:
    """One sandboxed environment, driven by the parent's requests."""

    def __init__(self, conn: Connection, functions: list[str]) -> None:
        self.conn = conn
        self.env, self.removed = sandboxed()
        self.printed = _Captured()
        self.env.add_router(self.printed)
        for name in functions:
            self.env.define_function(self._relay(name), name=name)
        self.templates: dict[str, Any] = {}

    def _relay(self, name: str) -> Any:
        """A Python function of the program's, called in the parent process."""
        def call(*args: Any) -> Any:
            self.conn.send(("call", name, tuple(_python(a) for a in args)))
            _, value = self.conn.recv()
            return _value(value)
        call.__name__ = name
        return call

    def load(self, path: str) -> None:
        self.printed.take()
        try:
            self.env.load(path)
        except clips.CLIPSError as e:
            raise _Failure(" ".join(str(e).split())) from None
        errors = self.printed.take()  # an error while evaluating a defglobal: load says nothing
        if errors:
            raise _Failure(errors)

    def reset(self) -> None:
        self.env.reset()

    def templates_(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.env.templates())

    def assert_fact(self, template: str, slots: dict[str, Any]) -> None:
        try:
            self._template(template).assert_fact(**{k: _value(v) for k, v in slots.items()})
        except (clips.CLIPSError, TypeError, ValueError, KeyError) as e:
            raise _Failure(f"cannot assert a {template!r} fact: {' '.join(str(e).split())}") from None

    def run(self, limit: int) -> tuple[int, bool]:
        """Firings, and whether rules were still waiting to fire."""
        self.printed.take()
        fired = self.env.run(limit)
        errors = self.printed.take()
        if errors:
            raise _Failure(errors)
        return fired, next(iter(self.env.activations()), None) is not None

    def run_and_read(self, limit: int, templates: tuple[str, ...]) -> tuple[int, bool, dict[str, list[dict[str, Any]]]]:
        fired, waiting = self.run(limit)
        return fired, waiting, {t: self.facts(t) for t in templates}

    def call(self, function: str, args: tuple[Any, ...]) -> Any:
        self.printed.take()
        try:
            fn = self.env.find_function(function)
        except LookupError:
            raise _Failure(f"the rule files define no function {function!r}") from None
        value = _python(fn(*(_value(a) for a in args)))
        errors = self.printed.take()
        if errors:
            raise _Failure(errors)
        return value

    def facts(self, template: str) -> list[dict[str, Any]]:
        """Iterating the template, not ``env.facts()``: the latter leaks CLIPS memory."""
        return [{k: _python(v) for k, v in dict(fact).items()} for fact in self._template(template).facts()]

    def _template(self, name: str) -> Any:
        tpl = self.templates.get(name)
        if tpl is None:
            try:
                tpl = self.templates[name] = self.env.find_template(name)
            except LookupError:
                raise _Failure(f"the rule files define no template {name!r}") from None
        return tpl


class _Failure(Exception):
    """A rule-file problem, sent to the parent as one message."""


OPS: dict[str, Callable[..., Any]] = {
    "removed": lambda engine: engine.removed,
    "load": _Engine.load,
    "reset": _Engine.reset,
    "templates": _Engine.templates_,
    "assert": _Engine.assert_fact,
    "run": _Engine.run,
    "run-and-read": _Engine.run_and_read,
    "call": _Engine.call,
    "facts": _Engine.facts,
}
"""What the parent may ask, by name."""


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
        return str(v)  # a Symbol or a String
    return v if isinstance(v, (int, float)) else str(v)


def serve(requests: Connection, answers: Connection, memory: int, functions: list[str]) -> None:
    """Answer the parent until it hangs up, then leave at once: nothing is left to save."""
    resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    engine = _Engine(_Duplex(requests, answers), functions)  # type: ignore[arg-type]
    while True:
        try:
            pending, op, args = requests.recv()
        except (EOFError, OSError):
            os._exit(0)
        try:
            for before, before_args in pending:  # facts and resets queued by the parent
                OPS[before](engine, *before_args)
            answers.send(("ok", OPS[op](engine, *args)))
        except _Failure as e:
            answers.send(("error", str(e)))
        except MemoryError:
            answers.send(("memory", ""))
            os._exit(3)
        except RecursionError:
            answers.send(("error", "the rules nest or recurse too deep for the engine"))


class _Duplex:
    """The two pipes as one connection, for the relayed function calls."""

    def __init__(self, requests: Connection, answers: Connection) -> None:
        self.recv, self.send = requests.recv, answers.send


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    fd_in, fd_out, mem = (int(a) for a in sys.argv[1:4])
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)  # nothing the C engine prints can reach the pipes
    serve(Connection(fd_in, writable=False), Connection(fd_out, readable=False), mem, sys.argv[4:])
