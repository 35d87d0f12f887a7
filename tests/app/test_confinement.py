"""Paths and sizes confined: a data file names files only inside its own folder (or one the
user names with --audio-dir), scene names are never paths, audio over the length limit is
refused from its header, and a long recording is heard utterance by utterance."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest

from virbot_vr.cli import main
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import data_path, scene_dir
from virbot_vr.house.trajectory import audio_folders, load_trajectory
from virbot_vr.speech.audio import MAX_WAV_S, RATE_HZ, utterances, write_wav
from virbot_vr.speech.voices import synthesize

HEADER = {"format": "virbot-trajectory", "version": 1, "scene": "kitchen", "user": "mother", "rate_hz": 90}
POSE = {"t": 0.0, "head": [1, 5, 1.6, 1, 0, 0, 0], "left": [1, 5.2, 0.8, 1, 0, 0, 0],
        "right": [1, 4.8, 0.8, 1, 0, 0, 0], "grip": {"left": 0.0, "right": 0.0}}
NBEST = [["robot come to the kitchen", 0.9]]


def _trajectory(folder: Path, speech: dict) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "t.jsonl"
    lines = [HEADER, POSE, {"t": 0.005, "speech": speech}, {**POSE, "t": 0.011}]
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    return path


def _wav_header(data_bytes: int, rate: int = RATE_HZ) -> bytes:
    return (b"RIFF" + struct.pack("<I", 36 + data_bytes) + b"WAVE" + b"fmt "
            + struct.pack("<IHHIIHH", 16, 1, 1, rate, rate * 2, 2, 16) + b"data" + struct.pack("<I", data_bytes))


@pytest.mark.parametrize("audio", ["../../../../etc/passwd", "/etc/passwd", "../outside.wav"])
@pytest.mark.parametrize("with_nbest", [False, True])
def test_audio_outside_the_trajectory_folder_is_refused(tmp_path: Path, audio: str, with_nbest: bool) -> None:
    (tmp_path / "outside.wav").write_bytes(b"RIFF")
    speech = {"audio": audio, **({"nbest": NBEST} if with_nbest else {})}
    path = _trajectory(tmp_path / "session", speech)
    with pytest.raises(VirbotError) as err:
        load_trajectory(path)
    assert err.value.line == 3 and "lies outside" in err.value.message and "--audio-dir" in err.value.message


def test_a_link_out_of_the_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "session").mkdir()
    (tmp_path / "session" / "in.wav").symlink_to("/etc/passwd")
    path = _trajectory(tmp_path / "session", {"audio": "in.wav", "nbest": NBEST})
    with pytest.raises(VirbotError, match=r"t\.jsonl:3: audio 'in.wav' lies outside"):
        load_trajectory(path)


def test_audio_inside_the_folder_or_a_named_one_is_read(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    inside = _trajectory(tmp_path / "a", {"audio": "sounds/go.wav", "nbest": NBEST})
    assert load_trajectory(inside).records[1].audio == "sounds/go.wav"
    write_wav(np.zeros(1600, dtype="<i2"), tmp_path / "recordings" / "go.wav")
    elsewhere = _trajectory(tmp_path / "b", {"audio": "go.wav", "nbest": NBEST})
    with audio_folders([tmp_path / "recordings"]):
        assert load_trajectory(elsewhere).records[1].audio == "go.wav"
    absolute = _trajectory(tmp_path / "c", {"audio": str(tmp_path / "recordings" / "go.wav"), "nbest": NBEST})
    assert main(["replay", str(absolute), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "t.jsonl:3: audio" in err and "lies outside" in err
    assert main(["replay", str(absolute), "--quiet", "--audio-dir", str(tmp_path / "recordings")]) == 0
    with pytest.raises(SystemExit) as exit:  # argparse's usage error
        main(["replay", str(absolute), "--quiet", "--audio-dir", str(tmp_path / "nowhere")])
    assert exit.value.code == 2 and "no such folder" in capsys.readouterr().err


@pytest.mark.parametrize("scene", ["../../../tmp/evil", "/etc/scene.toml", "kitchen/../kitchen"])
def test_a_story_names_a_scene_not_a_path(tmp_path: Path, scene: str) -> None:
    from virbot_vr.house.usersim import load_story

    text = (scene_dir() / "stories" / "put-that-there.toml").read_text()
    story = tmp_path / "s.toml"
    story.write_text(f"scene = {json.dumps(scene)}\n" + text)
    with pytest.raises(VirbotError) as err:
        load_story(story)
    assert err.value.line == 1 and "not a path" in err.value.message


def test_a_wav_whose_header_is_too_long_is_refused_unread(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    liar = tmp_path / "liar.wav"  # says two hours, holds one second
    liar.write_bytes(_wav_header(RATE_HZ * 2 * 7200) + bytes(RATE_HZ * 2))
    assert main(["listen", str(liar)]) == 2
    assert capsys.readouterr().err == f"virbot: {liar}: 7200 s of audio: at most {MAX_WAV_S:g} s is read\n"


def test_a_2gb_wav_is_refused_before_it_is_read(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    big = tmp_path / "big.wav"
    with big.open("wb") as f:  # sparse: no 2 GB written
        f.write(_wav_header(2_000_000_000))
        f.truncate(44 + 2_000_000_000)
    assert main(["listen", str(big)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "2000 MB of audio" in err


def test_a_long_recording_is_one_result_per_utterance(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    said = ["robot come to the kitchen", "robot bring me the milk", "robot go to the bedroom"]
    pause = np.zeros(RATE_HZ, dtype="<i2")
    samples = np.concatenate([part for text in said for part in (synthesize(text), pause)])
    assert len(utterances(samples)) == 3
    assert utterances(synthesize(said[0])) == [(0, len(synthesize(said[0])))]
    path = write_wav(samples, tmp_path / "three.wav")
    assert main(["listen", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert sum(line.startswith("# utterance at") for line in out) == 3
    assert [line for line in out if not line.startswith("#")] == [
        "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))",
        "(ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO user))",
        "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO bedroom))"]


def test_listen_with_the_open_vocabulary(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = write_wav(synthesize("robot go to the kitchen"), tmp_path / "go.wav")
    assert main(["listen", str(path), "--open-vocabulary"]) == 0
    out = capsys.readouterr().out
    assert "open vocabulary" in out
    assert out.splitlines()[-1] == "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))"


def test_the_bundled_data_names_no_path_outside(tmp_path: Path) -> None:
    for path in sorted(data_path("scenes").glob("*/trajectories/*.jsonl")):
        load_trajectory(path)  # every speech record's audio, if any, confined
