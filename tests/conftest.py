"""Shared fixtures: the real kitchen's language and House, built once per session (every
say and replay in the House starts from its reset state)."""

from __future__ import annotations

import pytest

from virbot_vr.app.house import House
from virbot_vr.language.understanding import Language, load_language


@pytest.fixture(scope="session")
def language() -> Language:
    return load_language()


@pytest.fixture(scope="session")
def house() -> House:
    return House()
