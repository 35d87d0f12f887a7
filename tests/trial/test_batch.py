"""virbot_vr.trial.batch: shards merged back in item order, here, in local processes and on a
local Ray cluster (started once for the module: it costs seconds); a failing shard retried,
then named; and the speech benchmark printing the same tables with one worker or two."""

from __future__ import annotations

import importlib.util
import os
import random
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from virbot_vr.core.errors import VirbotError
from virbot_vr.trial.batch import LOCAL, _chunks, ray_session, run_items

ITEMS = [f"item-{i}" for i in range(10)]
_SEEN: dict[str, int] = {}
"""What the initializer set up in this process (a worker's engines, in miniature)."""


def setup(offset: int) -> None:
    _SEEN["offset"] = offset
    _SEEN["setups"] = _SEEN.get("setups", 0) + 1


def draw(item: str) -> tuple[str, int, float]:
    """A random draw seeded by the item, not the process: the same wherever it runs."""
    index = int(item.rsplit("-", 1)[1])
    return item, index + _SEEN.get("offset", 0), random.Random(index).random()


def fails_on_seven(item: str) -> str:
    if item == "item-7":
        raise ValueError(f"no {item}")
    return item


def dies_on_seven(item: str) -> str:
    if item == "item-7":
        os._exit(3)  # a crashed engine: the worker process is gone, not an exception
    return item


def count_setups(item: str) -> int:
    return _SEEN["setups"]


EXPECTED = [(item, i + 100, random.Random(i).random()) for i, item in enumerate(ITEMS)]


@pytest.fixture(scope="module")
def ray_cluster() -> Iterator[int]:
    with ray_session(LOCAL, cpus=2) as cpus:
        yield cpus


def test_shards_are_consecutive_and_cover_every_item() -> None:
    assert _chunks(10, 3) == [range(0, 4), range(4, 7), range(7, 10)]
    assert _chunks(2, 2) == [range(0, 1), range(1, 2)]


def test_one_worker_and_two_give_the_same_results_in_item_order() -> None:
    here = run_items(draw, ITEMS, initializer=setup, initargs=(100,))
    assert here == EXPECTED
    assert run_items(draw, ITEMS, workers=2, initializer=setup, initargs=(100,)) == here
    assert run_items(draw, [], workers=2) == []


def test_the_initializer_runs_once_per_shard_not_per_item() -> None:
    _SEEN.clear()
    assert run_items(count_setups, ITEMS, initializer=setup, initargs=(0,)) == [1] * 10
    assert run_items(count_setups, ITEMS, workers=2, initializer=setup, initargs=(0,)) == [1] * 10  # fresh processes


def test_a_failing_shard_is_retried_then_named_with_its_items() -> None:
    done = []
    why = r"^shard 2/2 \(items 5-9\) failed twice, last: item 7: ValueError: no item-7$"
    with pytest.raises(VirbotError, match=why):
        run_items(fails_on_seven, ITEMS, workers=2, retries=1, progress=lambda n, total: done.append(n))
    assert done == [5]  # the other shard came back
    with pytest.raises(VirbotError, match=r"^shard 1/1 \(items 0-9\) failed 3 times, last: item 7: ValueError"):
        run_items(fails_on_seven, ITEMS, retries=2)


def test_a_worker_process_that_dies_is_a_failed_shard() -> None:
    with pytest.raises(VirbotError, match=r"^shard 2/2 \(items 5-9\) failed once, last: .*died \(exit status 3\)"):
        run_items(dies_on_seven, ITEMS, workers=2, retries=0)


def test_only_top_level_functions_can_go_to_workers() -> None:
    with pytest.raises(TypeError, match="not a top-level function"):
        run_items(lambda item: item, ITEMS, workers=2)


SCRIPT = """
import random, sys
from dataclasses import dataclass
from virbot_vr.trial.batch import run_items

@dataclass(frozen=True)
class Drawn:
    index: int
    value: float

def draw(index: int) -> Drawn:
    return Drawn(index, random.Random(index).random())

if __name__ == "__main__":
    got = run_items(draw, list(range(6)), workers=int(sys.argv[1]))
    assert all(type(d) is Drawn for d in got)  # this module's class, not a worker's copy
    print([d.value for d in got])
"""


def test_a_script_run_as_main_finds_its_functions_in_the_workers(tmp_path: Path) -> None:
    script = tmp_path / "script.py"
    script.write_text(SCRIPT, encoding="utf-8")
    outs = [subprocess.run([sys.executable, str(script), workers], capture_output=True, text=True, check=True).stdout
            for workers in ("1", "2")]
    assert outs[0] == outs[1] == f"{[random.Random(i).random() for i in range(6)]}\n"


def test_ray_on_a_local_cluster_gives_the_same_results(ray_cluster: int) -> None:
    assert ray_cluster == 2
    assert run_items(draw, ITEMS, workers=2, ray=LOCAL, initializer=setup, initargs=(100,)) == EXPECTED
    assert run_items(draw, ITEMS, workers=0, ray="auto", initializer=setup, initargs=(100,)) == EXPECTED  # per CPU
    with pytest.raises(VirbotError, match=r"^shard 2/2 \(items 5-9\) failed twice, last: item 7: ValueError"):
        run_items(fails_on_seven, ITEMS, workers=2, ray=LOCAL)


def test_ray_missing_is_one_line(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    with pytest.raises(VirbotError, match=r"^ray is not installed: pip install 'virbot-vr\[ray\]'$"):
        run_items(draw, ITEMS, workers=2, ray="auto")


def _speech_eval():
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "speech_eval.py"
    spec = importlib.util.spec_from_file_location("virbot_benchmark_speech_eval", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # as `virbot eval` loads it: workers find it by its file
    spec.loader.exec_module(module)
    return module


def test_the_speech_benchmark_prints_the_same_tables_with_two_workers(capsys: pytest.CaptureFixture) -> None:
    speech_eval = _speech_eval()
    tables = []
    for workers in ("1", "2"):
        assert speech_eval.main(["--commands", "2", "--snr", "5", "--nbest", "2", "--no-plot", "--workers",
                                 workers]) == 0
        out = capsys.readouterr().out
        assert f"({workers} process" in out
        tables.append(re.sub(r"(?m)^(speech benchmark|decoding alone)\b.*$", "", out))  # times differ
    assert tables[0] == tables[1] and "(a)lit" in tables[0]
