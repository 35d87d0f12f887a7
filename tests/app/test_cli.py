"""The CLI's conventions (issue 15): --json on every command that prints CDs or events, one
schema each, times that never decrease; --events; -q and -v; --version; `check FILE`;
summaries on success; subcommand help that names itself."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from virbot_vr.cli import main
from virbot_vr.core.schemas import schema
from virbot_vr.house.trajectory import resolve
from virbot_vr.speech.voices import Voice, speak_to_file

EVENT, CD = schema("event"), schema("cd")


def _objects(out: str, kind=EVENT) -> list[dict]:
    """Standard output as JSON Lines, each line checked against ``kind``'s schema."""
    objects = [json.loads(line) for line in out.splitlines()]
    assert objects, "no JSON lines"
    for obj in objects:
        assert kind.problem(obj) is None, (obj, kind.problem(obj))
    return objects


def _never_decrease(objects: list[dict]) -> None:
    times = [o["t"] for o in objects]
    assert times == sorted(times), times


def test_say_json_is_the_events_file(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """`say --json` prints the same lines as its --events file, the words heard first."""
    events = tmp_path / "e.jsonl"
    assert main(["say", "--json", "--events", str(events), "bring me that"]) == 1  # it asks where
    objects = _objects(capsys.readouterr().out)
    assert events.read_text().splitlines() == [json.dumps(o, sort_keys=True, separators=(",", ":")) for o in objects]
    assert objects[0]["source"] == "speech" and objects[0]["data"]["nbest"] == [["bring me that", 1.0]]
    _never_decrease(objects)  # the question back comes 2 s on, and nothing after it is dated before
    assert any(o["source"] == "fusion" and "point" in o.get("cd", "") for o in objects)


def test_replay_json_never_goes_back_in_time(capsys: pytest.CaptureFixture) -> None:
    assert main(["replay", "put-that-there", "--json"]) == 0
    objects = _objects(capsys.readouterr().out)
    _never_decrease(objects)
    assert {o["source"] for o in objects} >= {"perception", "speech", "language", "fusion", "planner", "robot"}


def test_session_json_and_events(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    turns = tmp_path / "turns.txt"
    turns.write_text("say robot go to the kitchen\nwait\nsay where is the robot\n")
    events = tmp_path / "e.jsonl"
    assert main(["session", str(turns), "--json", "--events", str(events)]) == 0
    objects = _objects(capsys.readouterr().out)
    _never_decrease(objects)
    assert len(events.read_text().splitlines()) == len(objects)
    assert any(o["source"] == "answer" and "kitchen" in o["text"] for o in objects)


def test_ask_echoes_each_question_and_fails_when_one_is_not_answered(capsys: pytest.CaptureFixture) -> None:
    assert main(["ask", "--trajectory", "put-that-there", "Where is the newspaper?", "fly to the moon"]) == 1
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert lines[0] == "> Where is the newspaper?" and "coffee table" in lines[1]
    assert lines[2] == "> fly to the moon"
    assert lines[3].endswith("[not answered]") and "NIL" not in lines[3].partition("  ")[0]
    assert err.splitlines() == ["virbot: 1 of 2 questions not answered"]
    assert main(["ask", "--trajectory", "put-that-there", "Where is the newspaper?"]) == 0


def test_ask_json_holds_the_questions(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    events = tmp_path / "e.jsonl"
    assert main(["ask", "--trajectory", "put-that-there", "--json", "--events", str(events),
                 "Where is the newspaper?", "Who has the newspaper?"]) == 0
    objects = _objects(capsys.readouterr().out)
    _never_decrease(objects)
    heard = [o["data"]["nbest"][0][0] for o in objects if o["source"] == "speech"]
    assert heard == ["Where is the newspaper?", "Who has the newspaper?"]
    assert sum(o["source"] == "answer" for o in objects) == 2
    assert len(events.read_text().splitlines()) == len(objects)


def test_understand_json_is_a_cd_per_line(capsys: pytest.CaptureFixture) -> None:
    assert main(["understand", "--json", "--explain", "bring me the milk and then go to the kitchen"]) == 0
    out, err = capsys.readouterr()
    cds = _objects(out, CD)
    assert [c["primitive"] for c in cds] == ["ATRANS", "PTRANS"]
    assert err.startswith("# 'bring me the milk")  # the explanation keeps standard output JSON
    assert main(["understand", "--json", "bring me the blorp"]) == 1
    refusal = _objects(capsys.readouterr().out, CD)
    assert refusal[0]["OBJECT"] == {"quote": "Sorry, I do not know what 'blorp' is."}


def test_listen_json_is_a_cd_per_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    wav = speak_to_file("robot, bring me the milk please", tmp_path / "milk.wav", Voice("en-us+f3", 140))
    assert main(["listen", str(wav), "--json", "--context", "making-breakfast", "--speaker", "mother"]) == 0
    out, err = capsys.readouterr()
    assert _objects(out, CD) == [{"primitive": "ATRANS", "ACTOR": "robot", "OBJECT": "milk", "FROM": "NIL",
                                  "TO": "mother"}]
    assert "# 1. " in err


def test_quiet_and_verbose(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    events = tmp_path / "e.jsonl"
    assert main(["replay", "put-that-there", "-q", "--events", str(events)]) == 0
    assert capsys.readouterr() == ("", "")
    assert len(events.read_text().splitlines()) > 10
    assert main(["replay", "put-that-there", "-v"]) == 0
    out, err = capsys.readouterr()
    assert "# replayed 11.7 s of trajectory" in err and out.startswith("3.27 perception")
    with pytest.raises(SystemExit) as usage:  # one or the other
        main(["replay", "put-that-there", "-q", "-v"])
    assert usage.value.code == 2 and "not allowed with argument" in capsys.readouterr().err


def test_version(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.startswith("virbot-vr 0.")


def test_benchmark_help_names_its_command(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit):
        main(["eval", "language", "--help"])
    assert capsys.readouterr().out.startswith("usage: virbot eval language ")


def test_simulate_and_import_csv_say_what_they_wrote(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "t.jsonl"
    assert main(["simulate", "put-that-there", "--out", str(out)]) == 0
    assert capsys.readouterr().out == (f"{out}: 1057 pose records at 90 Hz and 1 speech record over 11.73 s; "
                                       "mother in the kitchen\n")
    rows = ["t," + ",".join(f"{p}_{c}" for p in ("head", "left", "right") for c in ("x", "y", "z", "qw", "qx", "qy",
                                                                                   "qz"))]
    for i in range(3):
        rows.append(f"{i / 10}," + ",".join(["1,1,1.5,1,0,0,0"] * 3))
    csv = tmp_path / "poses.csv"
    csv.write_text("\n".join(rows) + "\n")
    assert main(["import-csv", str(csv), "--user", "mother", "--out", str(out)]) == 0
    assert capsys.readouterr().out.endswith(": 3 pose records at 10 Hz and 0 speech records over 0.20 s; "
                                            "mother in the kitchen\n")
    assert main(["check", str(csv)]) == 0


def test_check_names_files_by_kind(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    good_events = tmp_path / "good.jsonl"
    assert main(["say", "-q", "--events", str(good_events), "go to the kitchen"]) == 0
    backwards = tmp_path / "backwards.jsonl"
    lines = good_events.read_text().splitlines()
    backwards.write_text("\n".join([lines[-1], *lines[:-1]]) + "\n")
    story = tmp_path / "story.toml"
    story.write_text('user = "mother"\nstart = "kitchen"\n\n[[step]]\ndo = "walk"\nto = "the moon"\n')
    turns = tmp_path / "turns.txt"
    turns.write_text("say hello\nwait 1\nwait 9999\n")
    script = tmp_path / "mine.cd"
    script.write_text("(SCRIPT nothing\n")
    capsys.readouterr()
    files = [good_events, backwards, story, turns, script, resolve("put-that-there"), tmp_path / "missing.csv"]
    assert main(["check", *map(str, files)]) == 2
    out, err = capsys.readouterr()
    assert out == "checked 7 files: 5 problems\n"
    problems = err.splitlines()
    assert len(problems) == 5
    assert problems[0].startswith(f"{backwards}:2: time runs backwards")
    assert problems[1].startswith(f"{story}:4: walk: unknown to ")
    assert problems[2].startswith(f"{turns}:3: ")
    assert problems[3].startswith(f"{script}:")
    assert problems[4] == f"{tmp_path / 'missing.csv'}: no such file"
    assert main(["check", str(good_events), str(resolve("put-that-there"))]) == 0
    assert capsys.readouterr().out == "checked 2 files: no problems\n"


def test_trajectory_schema_takes_every_bundled_trajectory() -> None:
    trajectory = schema("trajectory")
    for name in ("breakfast-mother", "newspaper-father", "put-that-there", "questions-father"):
        for n, line in enumerate(resolve(name).read_text().splitlines(), 1):
            assert trajectory.problem(json.loads(line)) is None, (name, n)
    assert trajectory.problem({"t": 0.5, "head": [1, 2, 3], "left": [], "right": []}) is not None
    assert trajectory.problem({"t": 0.5, "speech": {"nbest": [["hello", "high"]]}}) is not None
    assert trajectory.problem({"format": "virbot-trajectory", "version": 2, "scene": "kitchen", "user": "mother",
                               "rate_hz": 90}) is not None


def test_check_a_scene_folder_of_ones_own(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """A scene outside scenes/ (a copy of the kitchen) is read with its own words; an object
    placed with a bare number is a file:line mistake, not a traceback."""
    import shutil

    from virbot_vr.core.files import data_path

    mine = tmp_path / "my-kitchen"
    shutil.copytree(data_path("scenes", "kitchen"), mine, ignore=shutil.ignore_patterns("speech", "trajectories"))
    assert main(["check", str(mine)]) == 0
    scene = mine / "scene.toml"
    text = scene.read_text()
    assert 'shelf = 2, at = [0.24, 7.45] }' in text  # the milk, on the fridge's shelf
    scene.write_text(text.replace('shelf = 2, at = [0.24, 7.45] }', 'shelf = 2, at = 5 }'))
    capsys.readouterr()
    assert main(["check", str(mine)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{scene}:") and "at must be [x, y]" in err and len(err.splitlines()) == 1


def test_a_csv_is_not_replayed(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    (tmp_path / "poses.csv").write_text("t\n")
    assert main(["replay", str(tmp_path / "poses.csv")]) == 2
    assert "`virbot import-csv` makes one of it" in capsys.readouterr().err
