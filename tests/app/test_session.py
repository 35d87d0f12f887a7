"""End to end: the bundled trajectories replayed in SAPIEN with the interface listening."""

from __future__ import annotations

import pytest

from virbot_vr.app.house import House
from virbot_vr.cli import main


@pytest.fixture(scope="module")
def breakfast(house: House):
    return house.replay("breakfast-mother")


def lines(session, *sources: str) -> list[str]:
    return [e.line() for e in session.events if e.source in sources]


def test_breakfast_picks_milk_activates_the_script_and_hands_over(breakfast) -> None:
    language = lines(breakfast, "language")
    assert "7.29 language chose 'robot bring the milk' in the context of making-breakfast" in language
    assert "27.70 language chose 'the food is ready': a step of a script" in language
    script = [e.text for e in breakfast.events if e.source == "script"]
    assert script[:2] == ["making-breakfast/enter seen: evidence 0.5 of 1",  # walking in is half a sign
                          "making-breakfast activated for mother (?actor = mother, ?actor-place = dining-room)"]
    assert "making-breakfast/pour observed (?container-obj = milk)" in script
    assert script[-4:] == ["making-breakfast/food-ready observed", "making-breakfast ended",
                           "having-breakfast activated for mother (?actor = mother)",
                           "making-breakfast/robot-serves due: goal for the planner"]
    fused = lines(breakfast, "fusion")
    assert fused == [
        "5.24 fusion (PTRANS (ACTOR robot) (OBJECT robot) (FROM bedroom) (TO kitchen)) (FROM from world)",
        "7.29 fusion (ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO mother))",  # unseen in the shut fridge
        "26.00 fusion (ATRANS (ACTOR robot) (OBJECT bread) (FROM counter) (TO mother)) (FROM from world)"]
    goal = [e for e in breakfast.events if e.data.get("goal") and e.source == "script"]
    assert str(goal[-1].cd) == "(PTRANS (ACTOR robot) (OBJECT food) (FROM kitchen) (TO dining-table))"


def test_put_that_there_fills_to_from_pointing(house: House) -> None:
    session = house.replay("put-that-there")
    assert lines(session, "fusion")[-1].endswith(
        "fusion (PTRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO coffee-table)) "
        "(TO from pointing)")  # FROM: the robot has not seen the shelf


def test_ask_answers_from_world_and_script(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["ask", "--trajectory", "breakfast-mother", "Where is the newspaper?", "Who has the milk?",
                 "What is the mother doing?", "Did the mother use a glass for the milk?"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[::2] == ["> Where is the newspaper?", "> Who has the milk?", "> What is the mother doing?",
                          "> Did the mother use a glass for the milk?"]
    out = lines[1::2]
    # the robot never saw the living room: it says where newspapers are kept
    assert out[0] == ("I have not seen the newspaper yet; it is usually on the coffee table, on the nightstand or "
                      "on the shelf  [unknown]")
    assert out[1].startswith("Nobody has the milk; it is on the kitchen table")
    assert "(DOING (ACTOR mother) (SCRIPT having-breakfast)" in out[2]
    assert out[3].startswith("Yes, I saw you pouring the milk into the glass") and out[3].endswith("[observed]")


def test_where_is_it_is_what_was_said_last(capsys: pytest.CaptureFixture[str]) -> None:
    """"It" is the newspaper the user had put there; who has "it" is no slot fusion fills: asked."""
    main(["ask", "--trajectory", "put-that-there", "Where is it?", "Who has it?"])
    assert capsys.readouterr().out.splitlines() == [
        "> Where is it?",
        "The newspaper is on the coffee table in the living room  (LOC (OBJECT newspaper) (AT coffee-table))  [world]",
        "> Who has it?",
        "Which one do you mean? Please name it  [unknown]"]


def test_same_trajectory_same_stream_byte_for_byte(house: House, breakfast) -> None:
    again = house.replay("breakfast-mother")
    assert [e.to_json() for e in again.events] == [e.to_json() for e in breakfast.events]


def test_breakfast_ends_with_the_robot_having_served(breakfast) -> None:
    """Asserted on the simulation: the bread is in the mother's hands, the food on the table."""
    sim = breakfast.robot.body.sim
    assert sim.given == {"bread": "mother"}
    assert sim.scene.support_at(sim.object_pose("food").p) == "dining-table"
    assert sim.scene.support_at(sim.object_pose("milk").p) == "kitchen-table"  # where she left it
    said = [e.text for e in breakfast.events if e.source == "say"]
    assert said == ["You have the milk already.", "Here is the bread."]
    done = [e.text for e in breakfast.events if e.source == "planner" and e.text.startswith("goal ")]
    assert done == ["goal done: arrived", "goal done: already-there", "goal done: delivered", "goal done: placed"]
    world = [str(e.cd) for e in breakfast.events if e.source == "world"]
    assert "(LOC (OBJECT food) (AT dining-table))" in world and "(POSSESS (OBJECT mother) (VALUE bread))" in world


def test_newspaper_father_gets_his_newspaper(house: House) -> None:
    session = house.replay("newspaper-father")
    sim = session.robot.body.sim
    assert sim.given == {"newspaper": "father"}
    paper = sim.object_pose("newspaper").p
    sofa = sim.scene.places["sofa"].xy
    assert abs(paper[0] - sofa[0]) < 0.05 and abs(paper[1] - sofa[1]) < 0.05
    assert [e.text for e in session.events if e.source == "say"] == ["Here is the newspaper."]


def test_questions_in_speech_records_are_answered_in_the_stream(house: House) -> None:
    session = house.replay("questions-father")
    answers = [(str(e.cd) if e.cd else "", e.text, e.data["basis"]) for e in session.events if e.source == "answer"]
    assert answers == [
        ("", "I have not seen the keys yet; they are usually on the nightstand or on the shelf", "unknown"),
        ("", "Nobody has the milk", "world"),
        ("", "I do not know what the mother is doing", "unknown")]
    chosen = [e.text for e in session.events if e.source == "language" and e.text.startswith("chose")]
    assert chosen[0] == "chose 'robot where are my keys'"  # "my cheese" names nothing in the house
