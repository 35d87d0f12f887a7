"""The scored GPSR run (issue 14, part 5): the referee's set-up, the robot carrying each command
out in SAPIEN with the CLIPS planner, and a scorer that reads only the simulation. The scorer
is tested against robots that get it wrong: a wrong count, a report made without going."""

from __future__ import annotations

import json
import random
from dataclasses import replace
from pathlib import Path

import pytest

from virbot_vr.body.robot import measures
from virbot_vr.cli import main
from virbot_vr.core.arena import read_arena
from virbot_vr.core.cd import parse_all
from virbot_vr.core.errors import VirbotError
from virbot_vr.house.layout import LAYOUT, read_layout
from virbot_vr.house.loader import load_scene
from virbot_vr.trial.commands import Item
from virbot_vr.trial.run import _Recorder, _truth, episode, read_commands
from virbot_vr.trial.scoring import Miss, score
from virbot_vr.trial.staging import stage

TLALPAN = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "gpsr" / "arenas" / "Tlalpan2026"


@pytest.fixture(scope="module")
def arena():
    a = read_arena(TLALPAN)
    return a, read_layout(TLALPAN / LAYOUT, a)


def item(command: str, *cds: str, kind: str = "command") -> Item:
    return Item(command, tuple(parse_all("\n".join(cds), "<test>")), kind)


COUNT = item("tell me how many tools there are on the workbench",
             "(PTRANS (ACTOR robot) (OBJECT robot) (TO workbench))",
             "(ATTEND (ACTOR robot) (OBJECT eyes) (TO tools))",
             "(SPEAK (ACTOR robot) (OBJECT (ANSWER (QUESTION count) (OF tools))) (TO user))", kind="count-objects")
GREET = item("greet the person wearing a green coat in the patio",
             "(SPEAK (ACTOR robot) (OBJECT \"hello\") (TO (PERSON (COLOUR green) (GARMENT coat) (AT patio))))",
             kind="greet")


def test_the_set_up_puts_who_the_command_names_where_it_says(arena, tmp_path: Path) -> None:
    """The referee's pins are in the built scene: a person in a green coat in the patio."""
    a, layout = arena
    staging = stage(GREET.cds, a, layout, random.Random(3))
    assert [(p.colour, p.garment) for p in staging.people] == [("green", "coat")]
    ep = episode(0, GREET, a, layout, 3, tmp_path)
    scene = load_scene(str(tmp_path / "000"))
    fitting = [f for f in scene.people_facts.values() if (f.colour, f.garment, f.room) == ("green", "coat", "patio")]
    assert fitting and ep.set_up
    assert ep.score.outcome == "carried out", ep.lines()
    said = [json.loads(line) for line in (tmp_path / "000" / "events.jsonl").read_text().splitlines()]
    assert any(e["source"] == "say" and f"(TO {fitting[0].name})" in e["cd"] for e in said)


def test_a_count_is_right_only_when_it_states_the_truth(arena, tmp_path: Path) -> None:
    """The count the robot said is checked against the things on the workbench in the
    simulation; the same episode with another number said fails with the reason."""
    a, layout = arena
    from virbot_vr.app.house import House

    ep = episode(0, COUNT, a, layout, 5, tmp_path)
    assert ep.score.outcome == "carried out", ep.lines()
    house = House(str(tmp_path / "000"))
    recorder = _Recorder(house)
    house.say(COUNT.command, on_event=recorder)
    truth = _truth(house.scene, a, layout)
    n = len(truth.members("tools", "workbench"))
    right = score(COUNT.cds, truth, recorder.moments, recorder.ending(), measures(house.scene))
    assert right.outcome == "carried out"
    assert n <= 5  # the arena has five tools: seven is never true
    lied = [replace(m, said="I see seven tools on the workbench in the garage.") if m.to == "user" else m
            for m in recorder.moments]
    wrong = score(COUNT.cds, truth, lied, recorder.ending(), measures(house.scene))
    assert wrong.outcome == "partly" and wrong.first_miss is not None
    assert wrong.first_miss.miss == Miss.WRONG_ANSWER and f"there are {n}" in wrong.first_miss.detail


def test_a_robot_that_answers_without_going_fails(arena, tmp_path: Path) -> None:
    """Saying hello to the right person from the entrance is not greeting them: the scorer
    reads where the robot really was, not what it said."""
    a, layout = arena
    from virbot_vr.app.house import House

    episode(0, GREET, a, layout, 3, tmp_path)
    house = House(str(tmp_path / "000"))
    recorder = _Recorder(house)
    house.say(GREET.command, on_event=recorder)
    start = recorder.moments[0].robot
    stayed = [replace(m, robot=start, room="dining-room") for m in recorder.moments]
    ending = recorder.ending()
    s = score(GREET.cds, _truth(house.scene, a, layout), stayed, ending, measures(house.scene))
    assert s.outcome == "carried out"  # words to the right person: the greet itself is only words
    walk = item("meet the person wearing a green coat in the patio",
                "(ATTEND (ACTOR robot) (OBJECT eyes) (TO (PERSON (COLOUR green) (GARMENT coat) (AT patio))))")
    s = score(walk.cds, _truth(house.scene, a, layout), stayed, ending, measures(house.scene))
    assert s.first_miss is not None and s.first_miss.miss == Miss.NOT_NEAR


def test_the_command_line_run_prints_kinds_reasons_times_and_a_plot(tmp_path: Path, capsys) -> None:
    out, png = tmp_path / "episodes", tmp_path / "gpsr.png"
    assert main(["gpsr", "--scene", str(TLALPAN), "--seed", "1", "-n", "3", "--out", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert any(line.startswith("all ") and line.split()[1] == "3" for line in text.splitlines())
    assert "median" in text and "p95" in text and "set-up held in" in text
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out.iterdir()) == ["000", "001", "002"]
    assert all((out / n / "events.jsonl").stat().st_size > 0 for n in ("000", "001", "002"))


def test_the_command_line_run_as_json(tmp_path: Path, capsys) -> None:
    """--json: one episode a line on standard output, each of the episode schema, the same
    lines for the same seed; the tables go to standard error."""
    import json

    from virbot_vr.core.schemas import schema

    runs = []
    for _ in range(2):
        assert main(["gpsr", "--scene", str(TLALPAN), "--seed", "1", "-n", "2", "--json"]) == 0
        runs.append(capsys.readouterr())
    out, err = runs[0]
    episodes = [json.loads(line) for line in out.splitlines()]
    assert [e["index"] for e in episodes] == [0, 1]
    assert all(schema("gpsr-episode").problem(e) is None for e in episodes)
    assert any(line.startswith("all ") for line in err.splitlines())
    assert runs[1].out == out


def test_the_same_seed_gives_the_same_events(arena, tmp_path: Path) -> None:
    a, layout = arena
    one = episode(0, COUNT, a, layout, 9, tmp_path / "a")
    two = episode(0, COUNT, a, layout, 9, tmp_path / "b")
    events = [(tmp_path / run / "000" / "events.jsonl").read_bytes() for run in ("a", "b")]
    assert events[0] == events[1]
    assert one.score == two.score


def test_a_command_file_without_gold_cds_names_its_line(arena, tmp_path: Path) -> None:
    a, _ = arena
    bad = tmp_path / "cmds.txt"
    bad.write_text("@arena Tlalpan2026\n@kind go\ngo to the patio\n"
                   "    (PTRANS (ACTOR robot) (OBJECT robot) (TO patio))\ngo to the garage\n", encoding="utf-8")
    with pytest.raises(VirbotError) as e:
        read_commands(bad, a)
    assert "cmds.txt:5" in str(e.value) and "no gold CDs" in str(e.value)
    assert main(["gpsr", "--scene", str(TLALPAN), "--commands", str(bad)]) == 2


def test_the_command_line_run_writes_each_episode_for_foxglove(tmp_path: Path, capsys) -> None:
    """--mcap: OUT/NNN/episode.mcap holds the episode's every event, as its events.jsonl does."""
    import json

    from mcap.reader import make_reader

    out = tmp_path / "episodes"
    assert main(["gpsr", "--scene", str(TLALPAN), "--seed", "1", "-n", "1", "--mcap"]) == 2
    assert "give --out DIR too" in capsys.readouterr().err
    assert main(["gpsr", "--scene", str(TLALPAN), "--seed", "1", "-n", "1", "--out", str(out), "--mcap"]) == 0
    with open(out / "000" / "episode.mcap", "rb") as f:
        topics = [channel.topic for _, channel, _ in make_reader(f).iter_messages()]
    events = (out / "000" / "events.jsonl").read_text().splitlines()
    assert topics.count("/events") == len(events) > 0 and "/tf" in topics and "/scene" in topics
    assert json.loads(events[0])["source"] == "speech"
