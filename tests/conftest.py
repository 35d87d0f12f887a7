"""Shared fixtures: the real kitchen's language and House, built once per session (every
say and replay in the House starts from its reset state), and the project's own arena
imported once (benchmarks/data/gpsr/arenas/Tlalpan2026, seed 0). Every event any test
makes is checked against the event schema (schemas/event.schema.json) as it goes to JSON."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from virbot_vr.app.house import House
from virbot_vr.cli import main
from virbot_vr.core import events
from virbot_vr.core.schemas import schema
from virbot_vr.language.understanding import Language, load_language

EVENT = schema("event")


@pytest.fixture(autouse=True)
def events_match_their_schema(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """Each event made during the test, in its JSON form (as an events file holds it), must
    validate: the schema documents every stream the suite produces."""
    made: list[events.Event] = []
    post_init = events.Event.__post_init__

    def noted(self: events.Event) -> None:
        post_init(self)
        made.append(self)

    monkeypatch.setattr(events.Event, "__post_init__", noted)
    yield
    for e in made:
        problem = EVENT.problem(json.loads(events.json_line(e)))
        assert problem is None, f"event {e.line()!r} breaks schemas/event.schema.json: {problem}"


@pytest.fixture(scope="session")
def language() -> Language:
    return load_language()


@pytest.fixture(scope="session")
def house() -> House:
    return House()


TLALPAN = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "gpsr" / "arenas" / "Tlalpan2026"
"""The project's own arena, in the published layout (tests need no ../shared)."""


@pytest.fixture(scope="session")
def tlalpan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Tlalpan2026 imported as a scene folder (vocabulary.toml and scene.toml): read only."""
    out = tmp_path_factory.mktemp("arena") / "tlalpan"
    assert main(["import-arena", str(TLALPAN), "--out", str(out)]) == 0
    return out
