"""Shared fixtures: the real kitchen's language, read once per session."""

from __future__ import annotations

import pytest

from virbot_vr.language.understanding import Language, load_language


@pytest.fixture(scope="session")
def language() -> Language:
    return load_language()
