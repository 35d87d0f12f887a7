"""Multi-turn sessions (``virbot session``): turns acted out by the user simulator in the
SAPIEN house, read by perception and the interface, the state kept between turns."""

from __future__ import annotations

from pathlib import Path

import pytest

from virbot_vr.app.dialogue import parse_turn, run_dialogue
from virbot_vr.app.house import House
from virbot_vr.cli import main
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import data_path

MORNING = data_path("scenes", "kitchen", "sessions", "morning.txt")


def said(session, source: str) -> list[str]:
    return [e.text for e in session.events if e.source == source]


@pytest.mark.parametrize("line, do, args", [
    ("point cup", "point", {"at": "cup"}),
    ("point cup left", "point", {"at": "cup", "hand": "left"}),
    ("point-at 1.2 0.4 0.8", "point", {"at": [1.2, 0.4, 0.8]}),
    ("hold milk", "grab", {"object": "milk"}),
    ("walk kitchen", "walk", {"to": "kitchen"}),
    ("wait 5", "wait", {"for": 5.0}),
    ("wait", "wait", {}),
])
def test_action_lines(house: House, line: str, do: str, args: dict) -> None:
    turn = parse_turn(line, 3, house.scene, "s.txt")
    assert turn is not None and (turn.do, dict(turn.args)) == (do, args)


@pytest.mark.parametrize("line", ["look for the cup", "walk faster", "wait here", "point at the cup",
                                  "say point cup", "stop"])
def test_words_that_start_like_an_action_are_said(house: House, line: str) -> None:
    turn = parse_turn(line, 1, house.scene, "s.txt")
    assert turn is not None and turn.do == "say"
    assert turn.text == (line[4:] if line.startswith("say ") else line)


@pytest.mark.parametrize("line, message", [
    ("point-at 1 2", "s.txt:7: point-at: give a point as three numbers, X Y Z in metres"),
    ("wait 0", "s.txt:7: wait: seconds must be a number above 0 and up to 240"),
    ("hold cup both", None),  # not a hand: words
])
def test_bad_action_lines_name_the_file_and_line(house: House, line: str, message: str | None) -> None:
    if message is None:
        turn = parse_turn(line, 7, house.scene, "s.txt")
        assert turn is not None and turn.do == "say"
        return
    with pytest.raises(VirbotError) as e:
        parse_turn(line, 7, house.scene, "s.txt")
    assert str(e.value) == message


def test_a_question_about_a_pointing_is_answered_by_name(house: House) -> None:
    """The robot asks which was meant; "the cup" completes the command it asked about."""
    session = run_dialogue(house, ["bring me that", "point cup", "the cup", "wait"], "mother")
    fused = said(session, "fusion")
    assert fused[-1] == "(FROM from world, OBJECT from answer)", fused  # the VR system saw where the cup is
    assert "Here is the cup." in said(session, "say")
    assert session.world.holder("cup") == "mother"
    assert session.ok


def test_stop_calls_off_the_goal_under_way(house: House) -> None:
    session = run_dialogue(house, ["walk dining-table", "bring me the bread", "wait 4", "stop"], "mother")
    assert "goal given up: stopped" in said(session, "planner")
    assert "I stopped." in said(session, "say")
    assert session.world.holder("bread") != "mother"


def test_the_robot_follows_the_tracked_user_who_walks_on_meanwhile(house: House) -> None:
    """'Follow me', then she walks to the living room before the robot has come to her: it
    goes on along her footsteps and stops behind her when she stands still."""
    session = run_dialogue(house, ["follow me", "walk living-room", "wait"], "mother")
    assert "I will follow you." in said(session, "say") and "We are in the living room." in said(session, "say")
    assert "goal done: followed" in said(session, "planner") and session.ok
    robot = house.sim.robot_pose.p[:2]
    assert house.scene.room_at(float(robot[0]), float(robot[1])) == "living-room"
    user = house.sim.user_xy()
    assert 0.5 < ((robot[0] - user[0]) ** 2 + (robot[1] - user[1]) ** 2) ** 0.5 < 2.0  # just behind her


def test_the_user_steps_up_to_a_thing_just_out_of_reach(house: House) -> None:
    """The mail lies on the far side of the coffee table from its stop: she steps closer to
    pick it up, and hands it to the robot for the father."""
    session = run_dialogue(house, ["walk coffee-table", "hold mail", "take this to the father", "wait"], "mother")
    assert house.sim.given.get("mail") == "father" and session.ok


def test_kind_words_are_answered_in_kind_not_refused(house: House) -> None:
    session = run_dialogue(house, ["hello robot", "thank you very much", "thanks, bring me the bread"], "mother")
    answers = said(session, "answer")
    assert answers[:2] == ["Hello.", "You are welcome."]
    assert not any("repeat" in e.text for e in session.events if e.source == "language")
    assert any("(OBJECT bread)" in str(e.cd) for e in session.events if e.source == "fusion")  # a command still


def test_this_is_what_the_speaker_holds_and_the_robot_takes_it(house: House) -> None:
    """Said with the cup in hand, "this" is the cup, though the finger points elsewhere; the
    robot comes, asks for it, takes it from her hand and carries it (perception sees her hand it over)."""
    session = run_dialogue(house, ["walk counter", "hold cup", "point sink", "take this to the kitchen table",
                                   "wait"], "mother")
    fused = [e for e in session.events if e.source == "fusion"]
    assert fused and fused[0].cd is not None and fused[0].cd.get("OBJECT") == "cup", [e.line() for e in fused]
    assert "OBJECT from held" in fused[0].text
    assert "Please give me the cup." in said(session, "say")
    assert "(ATRANS (ACTOR mother) (OBJECT cup) (FROM mother) (TO robot))" in [
        str(e.cd) for e in session.events if e.source == "perception"]
    assert house.scene.support_at(house.sim.object_pose("cup").p) == "kitchen-table" and session.ok


def test_a_session_file_replays_byte_identically(house: House) -> None:
    lines = MORNING.read_text().splitlines()
    turns = [t for n, text in enumerate(lines, 1) if (t := parse_turn(text, n, house.scene, "m")) is not None]
    assert len(turns) >= 20
    first = run_dialogue(house, lines, "mother").lines()
    assert first == run_dialogue(house, lines, "mother").lines()
    assert "I stopped." in "\n".join(first) and "Here is the spoon." in "\n".join(first)


def test_cli_session_from_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    turns = tmp_path / "turns.txt"
    turns.write_text("# the robot goes and comes back\ngo to the kitchen\nwait\n")
    assert main(["session", str(turns)]) == 0
    out = capsys.readouterr().out
    assert "language (PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO kitchen))" in out
    bad = tmp_path / "bad.txt"
    bad.write_text("go to the kitchen\nhold book\n")
    assert main(["session", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"virbot: {bad}:2: grab: the book is in the bedroom, the user in the kitchen (walk there first)"]


def test_pointing_at_a_bare_wall_is_pointing_at_the_room(house: House) -> None:
    """No furniture near the ray (a hallway wall): the room, where perception used to fail."""
    session = run_dialogue(house, ["walk hallway", "point-at 0.0 1.0 1.5"], "mother")
    attends = [str(e.cd) for e in session.events if e.source == "perception" and e.cd and e.cd.primitive == "ATTEND"]
    assert attends == ["(ATTEND (ACTOR mother) (OBJECT hand) (TO hallway))"]


def test_a_script_infers_no_walk_the_tracked_user_did_not_make(house: House) -> None:
    """Asking for the newspaper in the kitchen is reading the newspaper, but the mother was
    seen in the kitchen all along: nobody infers that she sat on the sofa."""
    session = run_dialogue(house, ["bring me the newspaper"], "mother")
    script = said(session, "script")
    assert script[0] == "reading-the-newspaper activated for mother (?actor = mother, ?reading = newspaper)"
    assert not any("inferred" in s for s in script), script


def test_bad_session_input_is_one_line(house: House, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    binary = tmp_path / "b.txt"
    binary.write_bytes(b"\xe8\x00\xff bring me the cup\n")
    assert main(["session", str(binary)]) == 2
    assert capsys.readouterr().err.strip() == (f"virbot: {binary}: not a text file (UTF-8): a session file is "
                                               "lines of text")
    with pytest.raises(SystemExit):
        main(["session", "--seed", "-1", str(binary)])
    assert "a whole number from 0" in capsys.readouterr().err
    with pytest.raises(VirbotError) as e:
        run_dialogue(house, ["put counter"], "mother", "s.txt")
    assert str(e.value) == "s.txt:1: put: the right hand holds nothing"


def test_what_the_robot_did_not_do_it_did_not_do_and_a_stop_is_no_failure(house: House) -> None:
    """Asked for the cup she holds, the robot does nothing: it did not bring it. Told to stop,
    the goals it drops are no work left undone."""
    session = run_dialogue(house, ["walk counter", "hold cup", "bring me the cup", "wait",
                                   "did you bring me the cup?", "bring me the bread", "bring me the glass",
                                   "stop"], "mother")
    assert "No, I did not" in [e.text for e in session.events if e.source == "answer"]
    assert not session.dropped


def test_a_gesture_long_after_the_question_is_no_answer(house: House) -> None:
    """The robot asked what was meant; ten seconds on, a pointing is about something else."""
    session = run_dialogue(house, ["bring me that", "wait 10", "point cup"], "mother")
    assert not any(e.source == "language" and e.text == "pointed again" for e in session.events)
    assert not any(e.data.get("goal") for e in session.events if e.source == "fusion")
