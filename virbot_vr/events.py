"""The event stream: the spine every subsystem appends to, and everything else reads.

The CLI's lines, the events.jsonl file, the viewer and the tests all read the same events,
so they cannot disagree. Events are values; their text forms are fixed so that the same
trajectory and seed give the same stream, byte for byte.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from .cd import CD


@dataclass(frozen=True)
class Event:
    """Something a subsystem perceived, understood, decided or did."""

    t: float
    """Simulation time, seconds since the start of the trajectory."""
    source: str
    """Who speaks: perception, speech, language, fusion, script, planner, robot, say, world."""
    cd: CD | None = None
    text: str = ""
    """What the event says when it is not a CD (an N-best list, a planner query, a reply)."""
    data: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)
    """Extra JSON-ready facts (scores, bindings, positions) for the events file and viewer."""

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


def write_jsonl(events: Iterable[Event], out: IO[str]) -> None:
    """One JSON object a line, keys sorted, so equal streams are equal bytes."""
    for e in events:
        out.write(json.dumps(e.to_json(), sort_keys=True, separators=(",", ":")) + "\n")


def save_jsonl(events: Iterable[Event], path: Path) -> None:
    with open(path, "w", encoding="utf-8") as f:
        write_jsonl(events, f)
