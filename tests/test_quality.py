"""The checks CI runs on the code itself, each as its own command from the project's venv:
the import contracts (.importlinter: the layers, one module per engine), ruff (the rules in
pyproject.toml's [tool.ruff]) and mypy ([tool.mypy]: strict for virbot_vr.core). ruff and
mypy keep their caches in .ruff_cache/ and .mypy_cache/, which ignore themselves in git."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _run(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(BIN / argv[0]), *argv[1:]], cwd=ROOT, capture_output=True, text=True, timeout=600)


def test_import_contracts_hold() -> None:
    run = _run("lint-imports", "--no-cache")
    assert run.returncode == 0 and " 0 broken" in run.stdout, run.stdout + run.stderr


def test_ruff_finds_nothing() -> None:
    run = _run("ruff", "check", "--output-format", "concise")
    assert run.returncode == 0, run.stdout + run.stderr


def test_mypy_finds_nothing() -> None:
    run = _run("mypy")  # the files it checks are pyproject.toml's; its cache makes a rerun quick
    assert run.returncode == 0, run.stdout + run.stderr
