"""Behaviour pinned byte for byte (tools/golden.py): the bundled trajectories' event streams,
the demo and 30 `virbot say` commands, against the outputs stored in tests/golden/."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parents[2] / "tools" / "golden.py"


def test_outputs_are_byte_identical_to_the_stored_ones(capsys: pytest.CaptureFixture[str]) -> None:
    spec = importlib.util.spec_from_file_location("golden", TOOL)
    assert spec and spec.loader
    golden = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(golden)
    status = golden.main([])
    out = capsys.readouterr().out
    assert status == 0, out
