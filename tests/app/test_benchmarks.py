"""The benchmarks run end to end (tiny sizes here): a later ``virbot eval`` calls main()."""

from __future__ import annotations

import importlib.util
import re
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


def test_pointing_benchmark_scores_every_gesture_at_every_jitter(capsys: pytest.CaptureFixture) -> None:
    bench = _load("pointing")
    code = bench.main(["--trials", "4", "--split", "dev"])
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.strip().split(" ")[0].endswith("°")]
    assert [r.split()[0] for r in rows] == [f"{j:.0f}°" for j in bench.JITTER_DEGREES]
    for row in rows:  # right / asked / wrong of every gesture, in the last column
        right, asked, wrong, total = (int(v) for v in re.findall(r"(\d+)/\s*(\d+)/\s*(\d+) of (\d+)", row)[-1])
        assert right + asked + wrong == total == 4
    assert code == (0 if "goals: met" in out else 1)


def test_replay_speed_benchmark(capsys: pytest.CaptureFixture) -> None:
    import os
    cores = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    code = _load("replay_speed").main(["--repeat", "1"])
    if cores:
        assert os.sched_getaffinity(0) == cores  # the benchmark gives the other cores back
    out = capsys.readouterr().out
    assert code in (0, 1)
    assert "breakfast-mother" in out and "x real time" in out and "goal >= 100x" in out


def test_dialogue_benchmark_loads_both_splits_and_scores_an_item(capsys: pytest.CaptureFixture) -> None:
    bench = _load("dialogue")
    for split in bench.SPLITS:
        items = bench.load(split)
        assert len({i.id for i in items}) == len(items)
        assert sum(i.kind == "question" for i in items) >= 150 and sum(i.kind == "command" for i in items) >= 150
    code = bench.main(["--split", "dev", "--only", "d-c-001"])
    out = capsys.readouterr().out
    assert "dev: 1 items" in out and re.search(r"commands\s+[01]/1 ", out)
    assert code == 1  # one item never meets a goal over questions it does not have


def test_dialogue_items_are_checked_as_the_robot_says_things() -> None:
    bench = _load("dialogue")
    said = bench._words("Sorry, I do not know what 'banana' is. | The cup is on the kitchen-table")
    assert bench._has(said, "banana") and bench._has(said, "kitchen table") and not bench._has(said, "kitchen chair")


def test_script_recognition_benchmark_scores_both_readers(capsys: pytest.CaptureFixture) -> None:
    code = _load("script_recognition").main(["--episodes", "3"])
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.strip().endswith("%") and line.strip()[0].isdigit()]
    assert [r.split()[0] for r in rows] == ["10%", "30%", "50%", "70%", "100%"]
    for row in rows:  # right + none + wrong = 100% for each reader
        shares = [float(v) for v in re.findall(r"([\d.]+)%", row)[1:]]
        assert abs(sum(shares[:3]) - 100) < 0.5 and abs(sum(shares[3:]) - 100) < 0.5
    assert code == (0 if "goals: met" in out else 1)


PLOTTED = [  # the cheap ones at their smallest (under 2 s each here); the rest take --plot the same way
    ("language_speed", ["--seconds", "0.1"]),
    ("context", []),
    ("gpsr", []),
    ("gpsr_eval", ["--count", "10", "--sweep", "10"]),
    ("script_recognition", ["--episodes", "2"]),
    ("fusion_cost", ["--seconds", "0.1", "--scripts", "4", "--passes", "2"]),
    ("arena_scenes", []),
    ("long_session", ["--commands", "12"]),
    ("replay_speed", ["--repeat", "1"]),
    ("deixis", ["--episodes", "1", "--split", "dev"]),
    ("pointing", ["--trials", "2", "--split", "dev"]),
    ("gpsr_tasks", ["-n", "1", "--arena", "Tlalpan2026", "--dev-only"]),
]


@pytest.mark.parametrize(("name", "argv"), PLOTTED, ids=[n for n, _ in PLOTTED])
def test_a_benchmark_draws_its_table_with_plot(name: str, argv: list[str], tmp_path: Path,
                                               capsys: pytest.CaptureFixture) -> None:
    import cv2

    out = tmp_path / "figures" / f"{name}.png"
    code = _load(name).main([*argv, "--plot", str(out)])
    printed = capsys.readouterr().out
    assert code in (0, 1)
    assert f"plot: {out}" in printed.splitlines()
    img = cv2.imread(str(out))
    assert img is not None and img.shape[1] == 1000 and img.shape[0] > 100


def test_a_benchmark_writes_no_plot_unasked_and_takes_png_only(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                               capsys: pytest.CaptureFixture) -> None:
    monkeypatch.chdir(tmp_path)
    bench = _load("language_speed")
    assert bench.main(["--seconds", "0.05"]) == 0
    assert "plot:" not in capsys.readouterr().out and not list(tmp_path.iterdir())
    with pytest.raises(SystemExit) as e:
        bench.main(["--seconds", "0.05", "--plot", "figures.jpg"])
    assert e.value.code == 2 and "name a .png file" in capsys.readouterr().err
