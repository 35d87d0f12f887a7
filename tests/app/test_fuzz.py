"""Fuzzing every input format: each bundled file, mutated by a seeded mutator, must load or
fail with one VirbotError of one line; never another exception, never a hang.

The mutations are what hand-edited and machine-written files get wrong: a line lost, doubled
or cut off, a number turned NaN, huge, negative or into text, a word nobody defined, a path
out of the folder, a byte that is not UTF-8, brackets nested deep. Seeds are fixed, so a
failure names the format and mutant that reproduce it; ``VIRBOT_FUZZ_SEED`` explores others.
"""

from __future__ import annotations

import io
import os
import random
import re
import signal
import wave
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import data_path
from virbot_vr.core.vocabulary import load_vocabulary
from virbot_vr.house.loader import load_scene
from virbot_vr.house.trajectory import CSV_COLUMNS, import_csv, load_trajectory
from virbot_vr.house.usersim import load_story
from virbot_vr.language.lexicon import load_lexicon
from virbot_vr.language.understanding import load_language
from virbot_vr.mind.planner import RULE_FUNCTIONS
from virbot_vr.mind.rulebase import RuleBase
from virbot_vr.mind.scripts import load_script
from virbot_vr.speech.audio import read_wav

SEED = int(os.environ.get("VIRBOT_FUZZ_SEED", "20261217"))
HANG_SECONDS = 20
"""A loader taking longer than this on a file of a few KB is hung."""

NUMBERS = ["nan", "NaN", "inf", "-inf", "-1", "0", "-0.0", "1e308", "1e-320", "99999999999999999999999",
           "1e400", "0x10", "1_0", "[]", "{}", '""', "true", "null", "-999999"]
WORDS = ["zorblax", "NIL", "nil", "?x", "", " ", "../../etc/passwd", "/etc/passwd", "kitchen", "robot",
         "ñandú", "a" * 5000, "(", ")", "[", "]", "{", "}", '"', "\\", "#", ";", "=", ",", ":", "\t"]


def mutate(text: str, rng: random.Random) -> tuple[str, str]:
    """One to three random edits of ``text``; (the result, what was done)."""
    done = []
    for _ in range(rng.randint(1, 3)):
        lines = text.split("\n")
        op = rng.randrange(10)
        i = rng.randrange(len(lines))
        if op == 0:
            del lines[i]
            done.append(f"deleted line {i + 1}")
        elif op == 1:
            lines.insert(i, lines[rng.randrange(len(lines))])
            done.append(f"copied a line before line {i + 1}")
        elif op == 2:
            cut = rng.randrange(len(text) + 1)
            done.append(f"cut at {cut}")
            text = text[:cut]
            continue
        elif op in (3, 4):
            numbers = list(re.finditer(r"-?\d+(\.\d+)?(e-?\d+)?", text))
            if numbers:
                m = rng.choice(numbers)
                new = rng.choice(NUMBERS)
                text = text[:m.start()] + new + text[m.end():]
                done.append(f"number at {m.start()} -> {new}")
            continue
        elif op in (5, 6):
            words = list(re.finditer(r"[A-Za-z][\w-]*", text))
            if words:
                m = rng.choice(words)
                new = rng.choice(WORDS + [w.group() for w in rng.sample(words, min(3, len(words)))])
                text = text[:m.start()] + new + text[m.end():]
                done.append(f"word at {m.start()} -> {new[:20]!r}")
            continue
        elif op == 7:
            at = rng.randrange(len(text) + 1)
            junk = rng.choice(["\x00", "\ufffd", "\u202e", "\r", "\x1b[2J", "\udcff"])
            text = text[:at] + junk + text[at:]
            done.append(f"inserted {junk!r} at {at}")
            continue
        elif op == 8:
            at = rng.randrange(len(text) + 1)
            depth = rng.choice([50, 700, 5000])
            opener, closer = rng.choice([("[", "]"), ("{", "}"), ("(", ")")])
            text = text[:at] + opener * depth + closer * depth + text[at:]
            done.append(f"nested {opener} {depth} deep at {at}")
            continue
        else:
            a, b = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[a], lines[b] = lines[b], lines[a]
            done.append(f"swapped lines {a + 1} and {b + 1}")
        text = "\n".join(lines)
    return text, "; ".join(done)


class _Hang(Exception):
    pass


def _alarm(signum: int, frame: Any) -> None:
    raise _Hang


def fuzz(name: str, base: str, write: Callable[[str], Path], load: Callable[[Path], object], count: int) -> None:
    """``count`` mutants of ``base`` written by ``write`` and read by ``load``."""
    rng = random.Random(f"{SEED}-{name}")
    failures = []
    previous = signal.signal(signal.SIGALRM, _alarm)
    try:
        for k in range(count):
            text, how = mutate(base, rng)
            path = write(text)
            signal.setitimer(signal.ITIMER_REAL, HANG_SECONDS)
            try:
                load(path)
            except VirbotError as e:
                if "\n" in str(e) or not str(e).strip():
                    failures.append(f"mutant {k} ({how}): a VirbotError of several lines: {str(e)[:200]!r}")
            except _Hang:
                failures.append(f"mutant {k} ({how}): hung for {HANG_SECONDS} s")
            except Exception as e:  # the defect this suite exists to find
                failures.append(f"mutant {k} ({how}): {type(e).__name__}: {str(e)[:200]}")
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
    finally:
        signal.signal(signal.SIGALRM, previous)
    assert not failures, f"{len(failures)} of {count} {name} mutants (seed {SEED}):\n" + "\n".join(failures[:8])


def _writer(path: Path, encoding_errors: str = "surrogateescape") -> Callable[[str], Path]:
    def write(text: str) -> Path:
        path.write_bytes(text.encode("utf-8", errors=encoding_errors))
        return path
    return write


KITCHEN = data_path("scenes", "kitchen")


@pytest.fixture(scope="module")
def home(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A scene folder of its own, so that mutants sit where their neighbours are expected."""
    root = tmp_path_factory.mktemp("fuzz")
    scene = root / "scenes" / "kitchen"
    (scene / "stories").mkdir(parents=True)
    (scene / "trajectories").mkdir()
    for f in ("vocabulary.toml", "scene.toml"):
        (scene / f).write_bytes((KITCHEN / f).read_bytes())
    (root / "scenes" / "lexicon.toml").write_bytes((KITCHEN.parent / "lexicon.toml").read_bytes())
    return root


def test_fuzz_vocabulary(home: Path) -> None:
    path = home / "scenes" / "kitchen" / "mutant-vocabulary.toml"
    fuzz("vocabulary", (KITCHEN / "vocabulary.toml").read_text(), _writer(path), load_vocabulary, 400)


def test_fuzz_lexicon(home: Path) -> None:
    vocabulary = load_vocabulary(KITCHEN / "vocabulary.toml")
    path = home / "scenes" / "kitchen" / "mutant-lexicon.toml"
    fuzz("lexicon", (KITCHEN.parent / "lexicon.toml").read_text(), _writer(path),
         lambda p: load_lexicon(vocabulary, p), 300)


def test_fuzz_scene(home: Path) -> None:
    path = home / "scenes" / "kitchen" / "mutant-scene.toml"
    fuzz("scene", (KITCHEN / "scene.toml").read_text(), _writer(path), load_scene, 200)


def test_fuzz_stories(home: Path) -> None:
    scene = load_scene()
    path = home / "scenes" / "kitchen" / "stories" / "mutant.toml"
    for story in sorted((KITCHEN / "stories").glob("*.toml")):
        fuzz(f"story {story.name}", story.read_text(), _writer(path), lambda p: load_story(p, scene), 100)


def test_fuzz_trajectories(home: Path) -> None:
    path = home / "scenes" / "kitchen" / "trajectories" / "mutant.jsonl"
    for trajectory in sorted((KITCHEN / "trajectories").glob("*.jsonl")):
        base = "\n".join(trajectory.read_text().split("\n")[:80])  # a few seconds: each mutant stays cheap
        fuzz(f"trajectory {trajectory.name}", base, _writer(path), load_trajectory, 100)


def test_fuzz_csv(tmp_path: Path) -> None:
    records = load_trajectory(KITCHEN / "trajectories" / "newspaper-father.jsonl").poses[:60]
    rows = [",".join(CSV_COLUMNS)]
    for r in records:
        rows.append(",".join(f"{v:.4f}" for v in (r.t, *r.head.to_list(), *r.hands["left"].to_list(),
                                                 *r.hands["right"].to_list(), r.grips["left"], r.grips["right"])))
    path = tmp_path / "vr.csv"
    fuzz("csv", "\n".join(rows) + "\n", _writer(path), lambda p: import_csv(p, "father"), 250)


def test_fuzz_scripts(tmp_path: Path) -> None:
    language = load_language()
    path = tmp_path / "mutant.cd"
    for script in sorted(data_path("scripts_cd").glob("*.cd")):
        fuzz(f"script {script.name}", script.read_text(), _writer(path), lambda p: load_script(p, language), 60)


def test_fuzz_rule_files(tmp_path: Path) -> None:
    """Each mutant in an engine process of its own (the costliest format: fewer mutants)."""
    functions = {name: (lambda *args: "no-path") for name in RULE_FUNCTIONS}
    path = tmp_path / "mutant.clp"
    fuzz("fusion rules", data_path("fusion", "fusion.clp").read_text(), _writer(path), lambda p: RuleBase([p]), 40)
    fuzz("planner rules", data_path("rules", "planner.clp").read_text(), _writer(path),
         lambda p: RuleBase([p], functions), 40)


def _wav_bytes() -> bytes:
    out = io.BytesIO()
    with wave.open(out, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(16000)
        t = np.arange(8000) / 16000
        w.writeframes((3000 * np.sin(2 * np.pi * 440 * t)).astype("<i2").tobytes())
    return out.getvalue()


def test_fuzz_wav_headers(tmp_path: Path) -> None:
    """The header's fields (sizes, channels, rate, sample width) set to wrong values, and
    the file cut or padded."""
    base = _wav_bytes()
    rng = random.Random(f"{SEED}-wav")
    path = tmp_path / "mutant.wav"
    values = [0, 1, 3, 255, 65535, 2**31 - 1, 2**32 - 1]
    failures = []
    for k in range(300):
        data = bytearray(base)
        how = []
        for _ in range(rng.randint(1, 3)):
            op = rng.randrange(4)
            if op == 0:  # a header field (4-byte or 2-byte) set to an edge value
                at = rng.choice([4, 16, 24, 28, 40])
                data[at:at + 4] = rng.choice(values).to_bytes(4, "little")
                how.append(f"u32 at {at}")
            elif op == 1:
                at = rng.choice([20, 22, 32, 34])
                data[at:at + 2] = rng.choice(values[:5]).to_bytes(2, "little")
                how.append(f"u16 at {at}")
            elif op == 2:
                cut = rng.randrange(len(data))
                del data[cut:]
                how.append(f"cut at {cut}")
            elif data:
                at = rng.randrange(min(44, len(data)))
                data[at] = rng.randrange(256)
                how.append(f"byte {at}")
        path.write_bytes(bytes(data))
        try:
            read_wav(path)
        except VirbotError as e:
            if "\n" in str(e):
                failures.append(f"mutant {k} ({', '.join(how)}): several lines")
        except Exception as e:
            failures.append(f"mutant {k} ({', '.join(how)}): {type(e).__name__}: {str(e)[:200]}")
    assert not failures, f"{len(failures)} of 300 WAV mutants (seed {SEED}):\n" + "\n".join(failures[:8])
