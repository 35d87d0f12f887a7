"""Item-wise work split into shards: in this process, in local processes, or as Ray tasks.

A benchmark whose items are independent (an utterance, a dialogue item) hands them to
:func:`run_items`; the results come back in item order, so whatever prints them prints the
same bytes with one worker or twenty. That holds only if an item's result depends on the
item alone: random draws are seeded by the item (its index), never by the process.

Shards are fixed by the item's index, never by timing: n shards of consecutive items, the
first len % n of them one item longer. Chunks, not round robin (item i in shard i % n),
because benchmarks list their items in cycles (the speech corpus takes its command kinds in
turn), which a stride of n aliases with: measured on the speech benchmark's default run (42
items, one core, 2 shards), the busier shard has 50.2% of the decoding time by chunks and
53.5% by round robin, which alone caps two workers at 1.87x.

Each shard is one task: a fresh process (or Ray task) that calls ``initializer(*initargs)``
once, to build its engines (a recogniser, a CLIPS environment, a SAPIEN scene), then ``fn``
on each of its items. Local processes are started with "spawn", not "fork": a forked child
inherits the parent's threads and engine handles half-made (SAPIEN's renderer, Ray's own
threads), and a spawned one costs only its imports (0.6 s for the speech benchmark), small
beside a shard. Measured, 36 utterances in 2 shards on 2 shared cores, twice each: fork 6.2
and 9.3 s, forkserver 7.7 and 6.9 s, spawn 8.4 and 6.7 s: fork's saving is inside the noise.

``fn`` and ``initializer`` must be top-level functions; a benchmark loaded by path (``virbot
eval``) or run as ``__main__`` is found again by its file in the worker.

Ray is optional (``pip install 'virbot-vr[ray]'``) and imported only here.
"""

from __future__ import annotations

import importlib
import importlib.util
import io
import multiprocessing
import multiprocessing.connection
import os
import pickle
import signal
import sys
import traceback
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Final, TypeVar

from ..core.errors import VirbotError

Item = TypeVar("Item")
Result = TypeVar("Result")

START_METHOD: Final = "spawn"
"""How local worker processes start (see the module's docstring for why not "fork")."""
LOCAL = "local"
"""``ray=LOCAL``: a fresh Ray cluster on this machine, for this call (or :func:`ray_session`)."""
NO_RAY = "ray is not installed: pip install 'virbot-vr[ray]'"
_ONE_MACHINE = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
_MAIN_ALIAS = "__virbot_main__"
"""The name the parent's ``__main__`` module has in a worker, loaded from its file (not
``__mp_main__``: in a Ray worker that is Ray's own main)."""


@dataclass(frozen=True)
class _Call:
    """A top-level function named so that another process can find it: by its module's name,
    or by the module's file where the name is no import path (loaded by path, or __main__)."""

    module: str
    name: str
    path: str | None

    @staticmethod
    def of(fn: Callable[..., Any]) -> _Call:
        name = getattr(fn, "__qualname__", "")
        module = sys.modules.get(getattr(fn, "__module__", "") or "")
        if module is None or not name or "<" in name or getattr(module, name, None) is not fn:
            raise TypeError(f"{fn!r} is not a top-level function of a module: workers cannot find it")
        path = getattr(module, "__file__", None)
        return _Call(module.__name__, name, os.path.abspath(path) if path else None)

    def resolve(self) -> Callable[..., Any]:
        fn = getattr(_module(self.module, self.path), self.name)
        assert callable(fn)
        return fn


def _module(name: str, path: str | None) -> ModuleType:
    """The worker's copy of the module ``name`` (the parent's ``__main__`` is the worker's
    :data:`_MAIN_ALIAS`)."""
    if name == "__main__":
        name = _MAIN_ALIAS
    if name in sys.modules:
        return sys.modules[name]
    if name != _MAIN_ALIAS and _importable(name):
        return importlib.import_module(name)
    if path is None:
        raise ImportError(f"cannot find module {name} in a worker")
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # before running it: its dataclasses look it up
    spec.loader.exec_module(module)
    return module


def _importable(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):  # a parent package missing, or a module without a spec
        return False


class _Unpickler(pickle.Unpickler):
    """Classes of the parent's ``__main__`` by the name they have on this side."""

    def __init__(self, data: bytes, renames: dict[str, str]) -> None:
        super().__init__(io.BytesIO(data))
        self.renames = renames

    def find_class(self, module: str, name: str) -> Any:
        return super().find_class(self.renames.get(module, module), name)


def _run_shard(fn: _Call, initializer: _Call | None, payload: bytes) -> bytes:
    """One shard, in a worker: its engines built once, then each of its items.

    Everything goes in and out as pickled bytes, unpickled only once the benchmark's module
    is loaded (its items and results are of its classes). Failures come back as values, so
    an exception that cannot be pickled still names its item."""
    index = None
    try:
        call = fn.resolve()
        init = initializer.resolve() if initializer else None
        initargs, pairs = _Unpickler(payload, {"__main__": _MAIN_ALIAS}).load()
        if init:
            init(*initargs)
        results = []
        for pair in pairs:
            index = pair[0]
            results.append(call(pair[1]))
        return pickle.dumps(("ok", results), pickle.HIGHEST_PROTOCOL)
    except Exception as e:  # the parent retries the shard, then reports it
        where = "its initializer" if index is None else f"item {index}"
        return pickle.dumps(("failed", f"{where}: {type(e).__name__}: {e}", traceback.format_exc()))


def _shard_process(conn: Any, fn: _Call, initializer: _Call | None, payload: bytes) -> None:
    """A local worker process: one shard, its answer sent back through ``conn``. Ctrl-C is
    the parent's to handle (it ends its workers): here it would only print a traceback."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    conn.send_bytes(_run_shard(fn, initializer, payload))
    conn.close()


class ShardFailed(Exception):
    """A shard's remote traceback, as the cause of the VirbotError that reports it."""


def run_items(fn: Callable[[Item], Result], items: Sequence[Item], *, workers: int = 1, ray: str | None = None,
              retries: int = 1, initializer: Callable[..., object] | None = None,
              initargs: tuple[Any, ...] = (), progress: Callable[[int, int], None] | None = None) -> list[Result]:
    """``[fn(item) for item in items]``, in ``workers`` shards run side by side.

    ``workers``: 1 runs here, in this process; more, in that many local processes, or Ray
    tasks with ``ray`` ("local": a fresh cluster on this machine; "auto": the one `ray start`
    made; or an address); 0: one per CPU (of this machine, or of the Ray cluster).
    ``initializer(*initargs)`` runs once per shard before its items (as multiprocessing's
    Pool has it). A shard that fails (an exception, a dead process) is run again ``retries``
    times; then a VirbotError names it and its items. ``progress(done, total)`` is told the
    items done as each shard ends (for progress). Results are in item order."""
    if workers < 0 or retries < 0:
        raise ValueError(f"workers and retries must be >= 0 (got {workers}, {retries})")
    fn_call, init_call = _Call.of(fn), _Call.of(initializer) if initializer else None
    if not items:
        return []
    if ray is None and workers == 1:  # here: no pickling, no processes
        return _here(fn, items, retries, initializer, initargs, progress)
    with _backend(ray, workers) as (cpus, run_shards):
        n = max(1, min(cpus, len(items)))
        shards = _chunks(len(items), n)
        payloads = [pickle.dumps((initargs, [(i, items[i]) for i in shard]), pickle.HIGHEST_PROTOCOL)
                    for shard in shards]
        done: dict[int, list[Result]] = {}
        why: dict[int, tuple[str, str]] = {}
        renames = {_MAIN_ALIAS: "__main__"}
        for _ in range(retries + 1):
            pending = [k for k in range(n) if k not in done]
            if not pending:
                break
            for k, answer in run_shards(fn_call, init_call, {k: payloads[k] for k in pending}):
                if isinstance(answer, bytes):
                    status, *rest = _Unpickler(answer, renames).load()
                    if status == "ok":
                        done[k] = rest[0]
                        if progress:
                            progress(sum(len(shards[j]) for j in done), len(items))
                        continue
                    why[k] = (rest[0], rest[1])
                else:
                    why[k] = (answer, "")
        for k in range(n):
            if k not in done:
                raise VirbotError(f"shard {k + 1}/{n} ({_items(shards[k])}) failed {_times(retries + 1)}, "
                                  f"last: {why[k][0]}") from ShardFailed(why[k][1] or why[k][0])
    out: list[Result] = [None] * len(items)  # type: ignore[list-item]
    for k, shard in enumerate(shards):
        for i, result in zip(shard, done[k], strict=True):
            out[i] = result
    return out


def _here(fn: Callable[[Item], Result], items: Sequence[Item], retries: int,
          initializer: Callable[..., object] | None, initargs: tuple[Any, ...],
          progress: Callable[[int, int], None] | None) -> list[Result]:
    """One shard, in this process (the reference the others must print the same as)."""
    why = ""
    for _ in range(retries + 1):
        index = None
        try:
            if initializer:
                initializer(*initargs)
            out = []
            for index, item in enumerate(items):
                out.append(fn(item))
                if progress:
                    progress(index + 1, len(items))
            return out
        except Exception as e:  # retried, then reported as the other backends do
            where = "its initializer" if index is None else f"item {index}"
            why = f"{where}: {type(e).__name__}: {e}"
            cause = e
    raise VirbotError(f"shard 1/1 ({_items(range(len(items)))}) failed {_times(retries + 1)}, "
                      f"last: {why}") from cause


def _chunks(count: int, n: int) -> list[range]:
    """``n`` runs of consecutive indices covering ``range(count)``, the first ones longer by one."""
    size, longer = divmod(count, n)
    starts = [k * size + min(k, longer) for k in range(n + 1)]
    return [range(a, b) for a, b in zip(starts, starts[1:])]


def _items(indices: range) -> str:
    return f"item {indices[0]}" if len(indices) == 1 else f"items {indices[0]}-{indices[-1]}"


def _times(n: int) -> str:
    return {1: "once", 2: "twice"}.get(n, f"{n} times")


Runner = Callable[[_Call, _Call | None, dict[int, bytes]], Iterator[tuple[int, bytes | str]]]
"""Runs shards (number -> payload) side by side: each one's answer, or why it gave none, as
each ends."""


@contextmanager
def _backend(ray: str | None, workers: int) -> Iterator[tuple[int, Runner]]:
    """How many shards to make, and what runs them."""
    if ray is None:
        yield workers or os.cpu_count() or 1, _local
        return
    with ray_session(ray, workers or None) as cpus:
        yield workers or cpus, _ray_shards


def _local(fn: _Call, initializer: _Call | None, payloads: dict[int, bytes]) -> Iterator[tuple[int, bytes | str]]:
    """Each shard in its own process, all at once (one that dies takes no other with it);
    the answers as they come."""
    ctx = multiprocessing.get_context(START_METHOD)
    running = {}
    try:
        for k, payload in payloads.items():
            receive, send = ctx.Pipe(duplex=False)
            process = ctx.Process(target=_shard_process, args=(send, fn, initializer, payload),
                                  name=f"virbot-shard-{k + 1}", daemon=True)
            process.start()
            send.close()  # ours: a dead child then reads as EOF, not a hang
            running[receive] = (k, process)
        waiting = list(running)
        while waiting:
            for ready in multiprocessing.connection.wait(waiting):
                assert isinstance(ready, multiprocessing.connection.Connection)
                receive = ready
                waiting.remove(receive)
                k, process = running[receive]
                try:
                    answer: bytes | str = receive.recv_bytes()
                except EOFError:
                    process.join()
                    answer = f"its worker process died (exit status {process.exitcode})"
                process.join()
                yield k, answer
    finally:
        for receive, (_, process) in running.items():
            receive.close()
            if process.is_alive():
                process.terminate()
                process.join()


# ----------------------------------------------------------------------------- Ray

def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise VirbotError(NO_RAY) from None
    return ray


@contextmanager
def ray_session(address: str = LOCAL, cpus: int | None = None) -> Iterator[int]:
    """Ray connected for the block (several :func:`run_items` calls then share one start-up,
    seconds); gives the cluster's CPUs. Inside one already connected, that one is used.

    "local" starts a cluster on this machine with ``cpus`` CPUs (default: all), listening on
    127.0.0.1 only, without dashboard; any other address joins a cluster. Ray's usage reports
    are off either way (``RAY_USAGE_STATS_ENABLED=0`` unless set)."""
    ray = _ray()
    if ray.is_initialized():
        yield int(ray.cluster_resources().get("CPU", 1))
        return
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no report home
    if address == LOCAL:
        with _loopback():
            ray.init(address=LOCAL, num_cpus=cpus or os.cpu_count() or 1, include_dashboard=False,
                     log_to_driver=False, logging_level="WARNING", object_store_memory=100 * 2 ** 20)
    else:
        try:
            ray.init(address=address, log_to_driver=False, logging_level="WARNING")
        except ConnectionError as e:
            raise VirbotError(f"cannot join the Ray cluster at {address}: {e}") from None
    try:
        yield int(ray.cluster_resources().get("CPU", 1))
    finally:
        ray.shutdown()


@contextmanager
def _loopback() -> Iterator[None]:
    """Ray's switch for a one-machine cluster (its default on Windows and macOS), while the
    cluster starts: every server then listens on 127.0.0.1. Without it Ray 2.61 takes the
    machine's address even when told 127.0.0.1, and its servers listen on all interfaces."""
    constants = sys.modules.get("ray._private.ray_constants")  # read when ray was imported: set it here too
    before, env = getattr(constants, "ENABLE_RAY_CLUSTER", None), os.environ.get(_ONE_MACHINE)
    os.environ[_ONE_MACHINE] = "0"  # for the processes it starts
    if before is not None:
        constants.ENABLE_RAY_CLUSTER = False  # type: ignore[union-attr]
    try:
        yield
    finally:
        if before is not None:
            constants.ENABLE_RAY_CLUSTER = before  # type: ignore[union-attr]
        if env is None:
            del os.environ[_ONE_MACHINE]
        else:
            os.environ[_ONE_MACHINE] = env


def _ray_shards(fn: _Call, initializer: _Call | None, payloads: dict[int, bytes]) -> Iterator[tuple[int, bytes | str]]:
    """Each shard a Ray task of one CPU (Ray's own retries off: ours count the same everywhere);
    the answers as they come."""
    ray = _ray()
    task = ray.remote(num_cpus=1, max_retries=0)(_run_shard)
    refs = {task.remote(fn, initializer, payload): k for k, payload in payloads.items()}
    waiting = list(refs)
    try:
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1)
            for ref in ready:
                try:
                    answer: bytes | str = ray.get(ref)
                except ray.exceptions.RayError as e:  # its worker died, or its node went away
                    lines = str(e).strip().splitlines()
                    answer = f"{type(e).__name__}: {lines[0] if lines else ''}"
                yield refs[ref], answer
    finally:
        for ref in waiting:
            ray.cancel(ref, force=True)
