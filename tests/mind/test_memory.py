"""The episodic memory and the answers it gives: what the robot saw people do, what it did
itself, what it was told, each said with how it knows and when; doors, what a place holds,
what someone holds, a thing shown."""

from __future__ import annotations

import pytest

from virbot_vr.app.dialogue import run_dialogue
from virbot_vr.app.house import House
from virbot_vr.core.beliefs import How
from virbot_vr.core.cd import parse
from virbot_vr.core.events import Event
from virbot_vr.mind.memory import Memory


def answers(session) -> list[str]:
    return [e.text for e in session.events if e.source == "answer"]


def test_memory_keeps_what_was_seen_done_and_told() -> None:
    m = Memory(watched=frozenset({"mother"}))
    m.note(Event(1.0, "perception", parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM kitchen) (TO dining-room))")))
    m.note(Event(2.0, "planner", parse("(ATRANS (ACTOR robot) (OBJECT cup) (FROM NIL) (TO mother))"), "goal"))
    m.note(Event(2.0, "planner", parse("(GRASP (ACTOR robot) (OBJECT cup) (FROM counter) (TO robot-hand))")))
    assert m.goal is not None and m.goal.get("OBJECT") == "cup"
    m.note(Event(4.0, "robot", None, "(grasp cup counter robot-hand)", {"ok": True}))
    m.note(Event(9.0, "planner", None, "goal done: delivered", {"ok": True}))
    m.heard(10.0, "mother", "thank you robot")
    assert [(e.t, e.how) for e in m.episodes] == [(1.0, How.PERCEIVED), (4.0, How.DONE), (9.0, How.DONE),
                                                  (10.0, How.TOLD)]
    assert m.goal is None and m.sees("robot") and m.sees("mother") and not m.sees("father")
    found = m.find(parse("(PTRANS (ACTOR mother) (OBJECT mother) (TO dining-room))"))
    assert found is not None and found.t == 1.0
    assert m.find(parse("(PTRANS (ACTOR mother) (OBJECT mother) (TO bedroom))")) is None


@pytest.fixture(scope="module")
def after_breakfast(house: House):
    """The father asks about what the mother did at breakfast, and the robot."""
    return run_dialogue(house, [
        "did the mother open the fridge?", "did the mother close the fridge?", "is the fridge open?",
        "did the mother go to the bedroom?", "did you bring the bread to the mother?", "did you bring the milk?",
        "did the mother ask you for the bread?", "what is on the dining table?", "what is the mother holding?",
        "does the mother have the bread?", "where is the fridge?", "what did the mother take out of the fridge?",
        "where did you put the food?", "did I ask for the newspaper?", "is there anything on the dining table?"],
        "father", after="breakfast-mother")


def test_questions_about_the_past_are_answered_from_what_was_seen_and_done(after_breakfast) -> None:
    said = answers(after_breakfast)
    assert said[0].startswith("Yes, I saw the mother opening the fridge ") and said[0].endswith(" seconds ago")
    assert said[1] == "No, I did not see the mother do that"  # she left it open
    assert said[2] == "Yes, the fridge is open"
    assert said[3] == "No, I did not see the mother do that"
    assert said[4].startswith("Yes, I brought the bread to the mother ")
    assert said[5] == "No, I did not"  # the father asks: bringing it to him, never done
    assert said[6].startswith("Yes, the mother told me ")
    assert said[7] == "On the dining table: the food"
    assert said[8] == "The mother is holding the bread"
    assert said[9] == "Yes: the mother has the bread"
    assert said[10] == "The fridge is in the kitchen"
    assert said[11].startswith("The milk: I saw the mother taking the milk ")
    assert said[12].startswith("On the dining table in the dining room: I put the food on the dining table ")
    assert said[13] == "No, I did not hear you say that"
    assert said[14] == "On the dining table: the food"


def test_questions_about_how_things_were(house: House) -> None:
    """"Was ...?" asks about the past: an act the robot knows of that left things so (or
    undid it), else how things are now; never a command ("was the fridge open?" is no
    "open the fridge")."""
    session = run_dialogue(house, ["was the fridge open?", "was the fridge closed?", "was the milk in the fridge?",
                                   "was the cupboard open?", "was the food on the dining table?",
                                   "where was the milk before?", "where was the bread before you brought it?"],
                           "father", after="breakfast-mother")
    said = answers(session)
    assert said[0].startswith("Yes, I saw the mother opening the fridge ")
    assert said[1].startswith("Yes, until I saw the mother opening the fridge ")
    assert said[2].startswith("Yes, I saw the mother taking the milk ")
    assert said[3] == "No, I did not see the cupboard open; the cupboard is closed"
    assert said[4].startswith("Yes, I put the food on the dining table ")
    assert said[5].startswith("The milk was in the fridge in the kitchen; I saw the mother taking the milk ")
    assert said[6].startswith("The bread was on the counter in the kitchen; I brought the bread to the mother ")
    assert not any(e.source == "planner" and e.text == "goal" and e.cd is not None and e.cd.primitive == "PROPEL"
                   for e in session.events)


def test_where_the_robot_has_not_been_it_goes_and_looks(house: House) -> None:
    """It says it has not been there, goes to see (opening the fridge to look inside, not the
    cupboard it is asked about), and tells her what it saw."""
    session = run_dialogue(house, ["what is in the fridge?", "is the cupboard open?", "wait"], "mother")
    assert answers(session) == ["I have not been in the kitchen yet; I will go and look",
                                "I have not been in the kitchen yet; I will go and see"]
    said = [e.text for e in session.events if e.source == "say"]
    assert said == ["I see the milk, the juice and the eggs in the fridge in the kitchen.", "The cupboard is closed."]
    assert all(e.cd is not None and e.cd.get("TO") == "mother" for e in session.events if e.source == "say")
    assert session.ok and house.sim.door_angles()["cupboard"] < 0.1 and house.sim.door_angles()["fridge"] < 0.1


def test_what_the_robot_is_doing_and_what_a_thing_shown_is(house: House) -> None:
    session = run_dialogue(house, ["what are you doing?", "bring me the bread", "wait 2", "what are you doing?",
                                   "walk counter", "hold cup", "what is this?", "what am I holding?"], "mother")
    said = answers(session)
    assert said[0] == "I am not doing anything right now"
    assert said[1] == "I am bringing the bread to you"
    assert said[2] == "It is the cup" and said[3] == "You are holding the cup"



def test_of_someone_only_heard_the_robot_says_what_they_last_said(house: House) -> None:
    session = run_dialogue(house, ["what is the father doing?"], "mother", after="questions-father")
    assert answers(session)[-1].startswith('I do not know; the father last spoke to me ')
    assert answers(session)[-1].endswith(': "what is the mother doing"')
