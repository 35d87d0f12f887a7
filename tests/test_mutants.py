"""The mutation check's list stays applicable: each mutant's text is in its file exactly once
and its tests exist (``tools/mutants.py`` runs them; a mutant that no longer applies would
prove nothing)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_mutant_applies_and_names_its_tests() -> None:
    spec = importlib.util.spec_from_file_location("mutants", ROOT / "tools" / "mutants.py")
    assert spec is not None and spec.loader is not None
    mutants = importlib.util.module_from_spec(spec)
    sys.modules["mutants"] = mutants  # its dataclasses look their module up
    spec.loader.exec_module(mutants)
    names = [m.name for m in mutants.MUTANTS]
    assert len(names) == len(set(names)) >= 6
    for m in mutants.MUTANTS:
        assert (ROOT / m.path).read_text(encoding="utf-8").count(m.old) == 1, m.name
        assert m.old != m.new and m.tests and all((ROOT / t).is_file() for t in m.tests), m.name
