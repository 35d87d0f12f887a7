"""The event stream: the spine every subsystem appends to, and everything else reads.

The CLI's lines, the events.jsonl file, the viewer and the tests all read the same events,
so they cannot disagree. Events are values; their text forms are fixed so that the same
trajectory and seed give the same stream, byte for byte.
"""

from __future__ import annotations

import fcntl
import json
import os
import stat
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from .cd import CD
from .errors import VirbotError


class Source(StrEnum):
    """Which subsystem an event comes from. A StrEnum: it equals, hashes, prints and goes
    into JSON as its word, so ``e.source == "planner"`` and the text forms stay as they are."""

    PERCEPTION = "perception"
    """What the simulation showed the user doing (a CD)."""
    SPEECH = "speech"
    """An utterance heard: its N-best list."""
    LANGUAGE = "language"
    """The reading chosen from an N-best list, and its CDs."""
    FUSION = "fusion"
    """A command completed from gestures and context, or a question back to the user."""
    SCRIPT = "script"
    """A script begun, a step seen, or a robot step issued as a goal."""
    PLANNER = "planner"
    """A goal, its sub-tasks, path queries and how it ended."""
    ROBOT = "robot"
    """A micro-instruction the body carried out."""
    SAY = "say"
    """Words the robot says."""
    ANSWER = "answer"
    """A question answered."""
    WORLD = "world"
    """A fact of the world model as a session ends."""


@dataclass(frozen=True)
class Event:
    """Something a subsystem perceived, understood, decided or did."""

    t: float
    """Simulation time, seconds since the start of the trajectory."""
    source: Source | str
    """Which subsystem speaks: always a Source once built; a plain word is taken and checked
    (an unknown one is a ValueError), so call sites may name it either way."""
    cd: CD | None = None
    text: str = ""
    """What the event says when it is not a CD (an N-best list, a planner query, a reply)."""
    data: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)
    """Extra JSON-ready facts (scores, bindings, positions) for the events file and viewer."""

    def __post_init__(self) -> None:
        if not isinstance(self.source, Source):
            object.__setattr__(self, "source", Source(self.source))

    def line(self) -> str:
        """The event as the CLI prints it: ``12.40 perception (GRASP ...)``."""
        body = " ".join(p for p in (str(self.cd) if self.cd else "", self.text) if p)
        return f"{self.t:.2f} {self.source} {body}"

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"t": round(self.t, 4), "source": self.source}
        if self.cd is not None:
            out["cd"] = str(self.cd)
        if self.text:
            out["text"] = self.text
        if self.data:
            out["data"] = self.data
        return out


def json_line(e: Event) -> str:
    """The event as one line of an events file: keys sorted, so equal streams are equal bytes."""
    return json.dumps(e.to_json(), sort_keys=True, separators=(",", ":")) + "\n"


def write_jsonl(events: Iterable[Event], out: IO[str]) -> None:
    """One JSON object a line, keys sorted, so equal streams are equal bytes."""
    for e in events:
        out.write(json_line(e))


class EventsFile:
    """An events file written as the events come, by one run at a time.

    The file is locked (``flock``) before it is emptied: a second run naming the same file
    stops at once with a one-line error instead of interleaving its lines with the first's.
    Each event goes out as one whole line straight to the file (no buffer to lose), and a line
    a signal cut short is completed on close: what a run wrote before it was interrupted or
    failed is valid JSON Lines.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        fd = os.open(str(path), os.O_WRONLY | os.O_CREAT | os.O_CLOEXEC, 0o644)  # not O_TRUNC: not before the lock
        try:
            regular = stat.S_ISREG(os.fstat(fd).st_mode)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise VirbotError("another run is writing this events file", str(path)) from None
            except OSError:
                if regular:
                    raise
            if regular:
                os.ftruncate(fd, 0)
        except BaseException:
            os.close(fd)
            raise
        self.fd: int | None = fd
        self._rest = b""
        """The part of a line not written yet (a signal arrived while it went out)."""

    def write(self, e: Event) -> None:
        if self.fd is None:
            raise ValueError("the events file is closed")
        self._rest += json_line(e).encode("utf-8")
        self._drain()

    def _drain(self) -> None:
        assert self.fd is not None
        while self._rest:
            n = os.write(self.fd, self._rest)
            self._rest = self._rest[n:]

    def close(self) -> None:
        """Finish the line under way, then let the next run have the file."""
        if self.fd is None:
            return
        try:
            self._drain()
        finally:
            os.close(self.fd)  # closing releases the lock
            self.fd = None

    def __enter__(self) -> EventsFile:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def save_jsonl(events: Iterable[Event], path: Path) -> None:
    with open(path, "w", encoding="utf-8") as f:
        write_jsonl(events, f)
