"""Shared fixtures: the real kitchen's language and House, built once per session (every
say and replay in the House starts from its reset state), and the project's own arena
imported once (benchmarks/data/gpsr/arenas/Tlalpan2026, seed 0)."""

from __future__ import annotations

from pathlib import Path

import pytest

from virbot_vr.app.house import House
from virbot_vr.cli import main
from virbot_vr.language.understanding import Language, load_language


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
