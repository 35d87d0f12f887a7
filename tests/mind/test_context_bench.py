"""The context benchmark (benchmarks/context.py) on its N-best data: the script's context must
keep choosing at least as well as measured, and better than taking hypothesis 1."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

BENCHMARK = Path(__file__).resolve().parents[2] / "benchmarks" / "context.py"
CONTEXT_RIGHT = 97
"""Utterances of benchmarks/data/context_nbest.txt read right with the script's context, as
measured (of 110; 93 before an unknown name after "the" made a hypothesis senseless, 92
before _Context looked at every slot; 87 without context, 19 taking hypothesis 1). It must
not fall."""


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("context_benchmark", BENCHMARK)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses need the module registered
    spec.loader.exec_module(module)
    return module


def test_main_prints_the_table(bench, capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main([]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("context benchmark: 110 N-best lists")
    rows = {line.split()[0]: line for line in out[2:]}
    assert set(rows) == {"making-breakfast", "having-breakfast", "reading-the-newspaper", "tidying-up",
                         "none", "overall"}
    right = int(rows["overall"].split()[5].split("/")[0])  # the context column: a floor, not a figure
    assert right >= CONTEXT_RIGHT and "/110" in rows["overall"]


def test_context_beats_first_hypothesis(bench, language) -> None:
    overall = bench.tally(bench.run(language=language))["overall"]
    assert overall["n"] == 110
    assert overall["context right"] >= CONTEXT_RIGHT
    assert overall["context right"] > overall["no context right"] > overall["first right"]


def test_cli_gives_the_same_choices(bench, language) -> None:
    cases = bench.load_cases()
    direct = bench.Reader(language)
    for case in cases:
        through_cli = bench.cli_outcome(case)
        assert through_cli.right("context") == direct.outcome(case).right("context"), case.line
