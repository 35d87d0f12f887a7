"""Replaying the bundled trajectories in SAPIEN gives exactly the CDs their stories imply,
byte for byte the same each time; the CLI keeps what it perceived before a bad line."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from virbot_vr.app.house import House
from virbot_vr.app.replay import replay
from virbot_vr.cli import main
from virbot_vr.core.events import write_jsonl
from virbot_vr.house.loader import load_scene
from virbot_vr.house.sim import Sim
from virbot_vr.house.trajectory import dumps, resolve
from virbot_vr.house.usersim import load_story, simulate

EXPECTED = {
    "breakfast-mother": [
        "perception (PTRANS (ACTOR mother) (OBJECT mother) (FROM dining-room) (TO kitchen))",
        'speech "robot come to the kitchen" 0.83 | "robot come to the chicken" 0.41',
        'speech "robot bring the mail" 0.61 | "robot bring the milk" 0.58 | "robot bring the ink" 0.40',
        "perception (PTRANS (ACTOR mother) (OBJECT mother) (FROM kitchen) (TO fridge))",
        "perception (MOVE (ACTOR mother) (OBJECT mother-hands) (TO fridge-handle))",
        "perception (PROPEL (ACTOR mother) (OBJECT fridge) (FROM mother-hands)"
        " (RESULT (STATE (OBJECT fridge) (VALUE open))))",
        "perception (GRASP (ACTOR mother) (OBJECT milk) (FROM fridge) (TO mother-hands))",
        "perception (PTRANS (ACTOR mother) (OBJECT mother) (FROM fridge) (TO kitchen-table))",
        "perception (PTRANS (ACTOR mother) (OBJECT milk) (FROM milk) (TO glass))",
        "perception (PTRANS (ACTOR mother) (OBJECT milk) (FROM mother-hands) (TO kitchen-table))",
        'speech "robot bring the bread" 0.72 | "robot bring the bed" 0.44',
        'speech "the food is ready" 0.80 | "the fruit is ready" 0.37',
    ],
    "newspaper-father": [
        'speech "robot bring the newspaper" 0.71 | "robot bring the milk" 0.44',
        "perception (ATTEND (ACTOR father) (OBJECT hand) (TO newspaper))",
    ],
    "put-that-there": [
        "perception (PTRANS (ACTOR mother) (OBJECT mother) (FROM kitchen) (TO dining-room))",
        "perception (PTRANS (ACTOR mother) (OBJECT mother) (FROM dining-room) (TO living-room))",
        'speech "put the newspaper over there" 0.77 | "put the newspaper over here" 0.52',
        "perception (ATTEND (ACTOR mother) (OBJECT hand) (TO coffee-table))",
    ],
}


def _untimed(events) -> list[str]:
    return [e.line().split(" ", 1)[1] for e in events]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bundled_trajectory_gives_the_story_cds(house: House, name: str) -> None:
    assert _untimed(replay(house, name).events) == EXPECTED[name]


def test_the_pointing_comes_with_the_words(house: House) -> None:
    events = replay(house, "put-that-there").events
    said = next(e for e in events if e.source == "speech")
    pointed = next(e for e in events if e.cd is not None and e.cd.primitive == "ATTEND")
    assert 0.0 <= pointed.t - said.t <= 2.0
    x, y, z = pointed.data["hit"]
    assert load_scene().support_at((x, y, z + 0.05)) == "coffee-table"


def test_the_door_really_swings_and_the_milk_moves(house: House) -> None:
    sim = house.sim
    result = replay(house, "breakfast-mother", sim=sim)
    assert result.frames > 2000
    assert sim.joints["fridge"].drive_target > 1.3
    assert float(sim.arts["fridge"].qpos[0]) > 1.3  # the joint angle, read from PhysX
    milk = sim.object_pose("milk").p
    assert sim.scene.support_at(milk) == "kitchen-table"
    assert abs(milk[0] - 2.50) < 0.03 and abs(milk[1] - 5.12) < 0.03
    assert sim.scene.support_at(sim.object_pose("eggs").p) == "fridge"


def _stream(events) -> bytes:
    out = io.StringIO()
    write_jsonl(events, out)
    return out.getvalue().encode()


def test_replay_is_deterministic(house: House) -> None:
    first = _stream(replay(house, "breakfast-mother").events)
    again = _stream(replay(house, "breakfast-mother").events)
    fresh = _stream(House().perceive("breakfast-mother").events)
    assert first == again == fresh


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_bundled_trajectories_are_what_their_stories_make(name: str) -> None:
    made = simulate(load_story(name))
    lines = [dumps(made.header)] + [dumps(r) for r in made.records]
    assert resolve(name).read_text().splitlines() == lines


def test_physics_only_replay_without_renderer(house: House) -> None:
    sim = Sim(load_scene(), visual=False)
    assert not sim.visual and sim.why_not_visual
    assert _untimed(replay(house, "put-that-there", sim=sim).events) == EXPECTED["put-that-there"]


def test_cli_replay_keeps_events_before_a_bad_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    lines = resolve("put-that-there").read_text().splitlines()
    bad_line = 950  # t = 10.5 s: after the ATTEND at 9.07 s
    lines[bad_line - 1] = lines[bad_line - 1].replace('"head":[', '"head":["x",', 1)
    path = tmp_path / "broken.jsonl"
    path.write_text("\n".join(lines) + "\n")
    events = tmp_path / "events.jsonl"
    code = main(["replay", str(path), "--events", str(events), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and f"broken.jsonl:{bad_line}:" in err[0] and "Traceback" not in err[0]
    kept = events.read_text().splitlines()
    assert sum('"source":"perception"' in k for k in kept) >= 3
    assert any("ATTEND" in k for k in kept)


def test_cli_replay_prints_event_lines(capsys: pytest.CaptureFixture) -> None:
    assert main(["replay", "newspaper-father"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert any(line.endswith("perception (ATTEND (ACTOR father) (OBJECT hand) (TO newspaper))") for line in out)
    assert any(' speech "robot bring the newspaper" 0.71' in line for line in out)


def test_cli_mistakes_are_one_line(capsys: pytest.CaptureFixture) -> None:
    assert main(["replay", "no-such-story"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no-such-story" in err[0]


def test_without_vulkan_replay_runs_and_snapshot_says_why(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    env = {**os.environ, "VK_ICD_FILENAMES": str(tmp_path / "no-such-icd.json")}

    def virbot(*args: str) -> subprocess.CompletedProcess:
        code = f"import sys; from virbot_vr.cli import main; sys.exit(main({list(args)!r}))"
        return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)

    shot = virbot("snapshot", "--out", str(tmp_path / "x.png"))
    assert shot.returncode == 2 and not (tmp_path / "x.png").exists()
    assert shot.stderr.strip().count("\n") == 0 and "cannot render" in shot.stderr and "Traceback" not in shot.stderr
    events = tmp_path / "events.jsonl"
    run = virbot("replay", "put-that-there", "--quiet", "--events", str(events))
    assert run.returncode == 0, run.stderr
    assert "(ATTEND (ACTOR mother) (OBJECT hand) (TO coffee-table))" in events.read_text()


@pytest.mark.parametrize("argv", [
    ["replay", "put-that-there", "--snapshots", "SNAPS", "--every", "0"],
    ["replay", "put-that-there", "--snapshots", "SNAPS", "--every", "nan"],
    ["snapshot", "--trajectory", "put-that-there", "--at", "-5", "--out", "SNAPS/a.png"],
])
def test_cli_refuses_bad_seconds(tmp_path: Path, capsys: pytest.CaptureFixture, argv: list[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main([a.replace("SNAPS", str(tmp_path)) for a in argv])
    assert stop.value.code == 2
    assert "number of seconds" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("argv, message", [
    (["view", "--port", "99999"], "expected a port from 1024 to 65535"),
    (["import-csv", "x.csv", "--user", "mother", "--rate", "-5", "--out", "x.jsonl"], "expected frames per second"),
    (["say", "robot bring the milk " * 100], "at most 1000"),
])
def test_cli_refuses_bad_numbers(capsys: pytest.CaptureFixture, argv: list[str], message: str) -> None:
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2 and message in capsys.readouterr().err


def test_one_snapshot_is_a_png(capsys: pytest.CaptureFixture) -> None:
    assert main(["snapshot", "--out", "x.jpg"]) == 2  # refused before the house is built
    assert capsys.readouterr().err == "virbot: one picture is a PNG: name a .png file, not 'x.jpg'\n"


def test_an_output_that_cannot_be_written_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["replay", "put-that-there", "--quiet", "--events", str(tmp_path)]) == 2  # a folder
    assert capsys.readouterr().err == f"virbot: {tmp_path}: Is a directory\n"
    assert main(["replay", "put-that-there", "--quiet", "--events", str(tmp_path / "no" / "e.jsonl")]) == 2
    assert capsys.readouterr().err == f"virbot: {tmp_path / 'no' / 'e.jsonl'}: No such file or directory\n"


# ------------------------------------------------------------------------------ writers and Ctrl-C

def test_a_second_run_on_the_same_events_file_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Two runs writing one events file interleaved their lines; the second now stops at once."""
    from virbot_vr.core.events import Event, EventsFile

    path = tmp_path / "events.jsonl"
    with EventsFile(path) as first:  # the events file of a run under way
        first.write(Event(0.0, "speech", None, "first"))
        assert main(["replay", "put-that-there", "--quiet", "--events", str(path)]) == 2
        err = capsys.readouterr().err.splitlines()
        assert err == [f"virbot: {path}: another run is writing this events file"]
        first.write(Event(1.0, "speech", None, "first again"))
    assert path.read_text() == ('{"source":"speech","t":0.0,"text":"first"}\n'
                                '{"source":"speech","t":1.0,"text":"first again"}\n')
    assert main(["replay", "put-that-there", "--quiet", "--events", str(path)]) == 0  # free again
    assert "first" not in path.read_text()


def _interrupted(argv: list[str], ignore_sigint: bool) -> tuple[int, str]:
    """Run ``virbot ARGV`` and press Ctrl-C halfway: once its output fills a one-page pipe
    it cannot finish before SIGINT arrives. The exit status and stderr.

    ``ignore_sigint``: start it the way a script's background job starts (SIGINT ignored)."""
    import fcntl
    import signal
    import subprocess
    import sys
    import termios
    import time

    def child() -> None:
        if ignore_sigint:
            signal.signal(signal.SIGINT, signal.SIG_IGN)

    proc = subprocess.Popen([sys.executable, "-u", "-c", "from virbot_vr.cli import entry; entry()", *argv],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=child)
    try:
        size = fcntl.fcntl(proc.stdout.fileno(), 1031, 4096)  # F_SETPIPE_SZ: one page
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            queued = fcntl.ioctl(proc.stdout.fileno(), termios.FIONREAD, b"\0\0\0\0")
            if int.from_bytes(queued, "little") > size - 400:  # more than a long line from full
                break
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.02)
        proc.send_signal(signal.SIGINT)
        proc.stdout.read()
        return proc.wait(30), proc.stderr.read().decode()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()


def test_ctrl_c_in_replay_is_one_line_and_keeps_the_events(tmp_path: Path) -> None:
    import json

    events = tmp_path / "events.jsonl"
    code, err = _interrupted(["replay", "breakfast-mother", "--events", str(events)], ignore_sigint=True)
    assert (code, err) == (130, "virbot: interrupted\n")
    kept = [json.loads(line) for line in events.read_text().splitlines()]  # every line whole
    assert 10 < len(kept) < 117 and events.read_text().endswith("\n")


def test_ctrl_c_in_say_is_one_line() -> None:
    four = "robot bring the milk and then bring the bread and then bring the newspaper and then bring the cup"
    assert _interrupted(["say", four], ignore_sigint=False) == (130, "virbot: interrupted\n")


def test_demo_says_as_many_snapshots_as_it_writes(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """It said 3 and wrote 5: the two pictures of how the robot left the house were not counted."""
    assert main(["demo", "--out", str(tmp_path), "--every", "20", "--json"]) == 0
    written = sorted(p.name for p in (tmp_path / "snapshots").iterdir())
    assert written == ["house-final.png", "kitchen-0000.00.png", "kitchen-0020.00.png", "robot-final.png"]
    out, err = capsys.readouterr()
    assert f"# 4 snapshots in {tmp_path / 'snapshots'}" in err.splitlines()
    # its events file holds the questions and answers too, in time order, each an event of the
    # schema, and --json printed the same lines
    events = tmp_path / "events.jsonl"
    assert out == events.read_text()
    assert main(["check", str(events)]) == 0
    assert sum('"source":"answer"' in line for line in events.read_text().splitlines()) == 5
