"""The benchmarks run end to end (tiny sizes here): a later ``virbot eval`` calls main()."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"bench_{name}", BENCH / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_pointing_benchmark_prints_each_noise_level(capsys: pytest.CaptureFixture) -> None:
    code = _load("pointing").main(["--trials", "4"])
    out = capsys.readouterr().out
    assert code in (0, 1)
    for noise in ("0°", "3°", "7°", "12°"):
        assert out.count(f" {noise} ") == 2  # random and separated targets
    assert "pointing accuracy, random targets: 4 trials" in out


def test_replay_speed_benchmark(capsys: pytest.CaptureFixture) -> None:
    import os
    cores = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    code = _load("replay_speed").main(["--repeat", "1"])
    if cores:
        assert os.sched_getaffinity(0) == cores  # the benchmark gives the other cores back
    out = capsys.readouterr().out
    assert code in (0, 1)
    assert "breakfast-mother" in out and "x real time" in out and "goal >= 100x" in out
