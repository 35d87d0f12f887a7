"""The GPSR command generator (benchmarks/gpsr_generator.py): the dev commands it writes are
the same for a seed, cover every clause kind of docs/gpsr.md, and carry labels that are real
CDs in the arena's words."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmarks.gpsr_generator import KINDS, arena_atoms, atoms_of, format_items, generate, main
from virbot_vr.core.arena import Arena, read_arena
from virbot_vr.core.cd import parse_all

TLALPAN = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "gpsr" / "arenas" / "Tlalpan2026"


@pytest.fixture(scope="module")
def arena() -> Arena:
    return read_arena(TLALPAN)


def test_same_seed_same_items(arena: Arena) -> None:
    assert generate(arena, 7, 300) == generate(arena, 7, 300)


def test_different_seeds_differ(arena: Arena) -> None:
    assert [i.command for i in generate(arena, 1, 100)] != [i.command for i in generate(arena, 2, 100)]


def test_every_kind_and_only_arena_atoms(arena: Arena) -> None:
    items = generate(arena, 0, 2000)
    seen = {k for item in items for k in item.kind.split("+")}
    assert seen == set(KINDS)
    allowed = arena_atoms(arena)
    for item in items:
        assert item.cds and "_" not in item.command
        assert len(item.kind.split("+")) <= 4
        assert set().union(*(atoms_of(cd) for cd in item.cds)) <= allowed, item


def test_labels_read_back(arena: Arena) -> None:
    """The file written is what the evaluator reads: each command, then its CDs indented."""
    items = generate(arena, 3, 200)
    text = format_items(items, "Tlalpan2026")
    commands = [line for line in text.splitlines() if line and line[0] not in " #@"]
    assert commands == [i.command for i in items]
    cds = parse_all("\n".join(line for line in text.splitlines() if line.startswith("    ")))
    assert cds == [cd for i in items for cd in i.cds]


def test_command_line_writes_a_file(tmp_path: Path) -> None:
    out = tmp_path / "dev.txt"
    assert main([str(TLALPAN), "--seed", "5", "--count", "20", "--out", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert text.count("\n@arena Tlalpan2026\n") == 1 and "@kind " in text
