"""Scripts: the paper's section 4 — activation, binding, inference, context, questions."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from virbot_vr.cli import main
from virbot_vr.core.cd import CD, Quote, parse
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.events import Event
from virbot_vr.core.files import data_path
from virbot_vr.core.world import WorldState
from virbot_vr.house.loader import load_scene
from virbot_vr.language.understanding import Language
from virbot_vr.mind.scripts import STALE_S, ScriptTracker, context_for, load_script, load_scripts


@pytest.fixture()
def tracker(language: Language) -> ScriptTracker:
    return ScriptTracker(load_scripts(language), language)


def say(tracker: ScriptTracker, language: Language, t: float, who: str, text: str) -> list[Event]:
    """What the replay loop does with an utterance: its SPEAK, then each command."""
    reading = language.read(text, who)
    events = tracker.observe(CD.of("SPEAK", actor=who, object=Quote(text), to="robot"), t)
    for cd in reading.cds:
        events += tracker.observe(CD.of("SPEAK", actor=who, object=cd, to="robot"), t)
        events += tracker.observe(cd, t)
    return events + tracker.goals(t)


def texts(events: list[Event]) -> list[str]:
    return [e.text for e in events]


def test_the_four_scripts_load_with_their_steps(language: Language) -> None:
    scripts = load_scripts(language)
    assert list(scripts) == ["having-breakfast", "making-breakfast", "reading-the-newspaper", "tidying-up"]
    mb = scripts["making-breakfast"]
    assert mb.next == "having-breakfast" and mb.likely == {"food", "kitchen-tool"}
    assert [s.name for s in mb.steps][:3] == ["enter", "call-robot", "robot-comes"]
    assert len(mb.step("go-to-storage").cds) == 1 and len(mb.step("food-ready").cds) == 3
    assert "ends" in mb.step("food-ready").flags and "robot" in mb.step("robot-serves").flags


def test_making_breakfast_as_the_paper_tells_it(tracker: ScriptTracker, language: Language) -> None:
    # Walking into the kitchen is half a sign: people go through kitchens for many reasons.
    ev = tracker.observe(parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM hallway) (TO kitchen))"), 1.0)
    assert texts(ev) == ["making-breakfast/enter seen: evidence 0.5 of 1"]
    # "Robot come to the kitchen" is the second: the script is active, both steps observed; the
    # command itself covers the robot step
    ev = say(tracker, language, 2.0, "mother", "Robot, please come to the kitchen")
    assert texts(ev) == ["making-breakfast activated for mother (?actor = mother, ?actor-place = hallway)",
                         "making-breakfast/enter observed", "making-breakfast/call-robot observed",
                         "making-breakfast/robot-comes observed"]
    for t, cd in [(3.0, "(PTRANS (ACTOR mother) (OBJECT mother) (FROM kitchen) (TO fridge))"),
                  (4.0, "(MOVE (ACTOR mother) (OBJECT mother-hands) (TO fridge-handle))"),
                  (5.0, "(PROPEL (ACTOR mother) (OBJECT fridge) (FROM mother-hands))"),
                  (6.0, "(GRASP (ACTOR mother) (OBJECT milk) (FROM fridge) (TO mother-hands))")]:
        assert tracker.observe(parse(cd), t), cd
    inst = tracker.active["mother"]
    assert inst.bindings["?storage"] == "fridge" and inst.bindings["?food"] == "milk"
    assert inst.state("take-food").status == "observed" and inst.state("pour").status == "pending"
    ev = say(tracker, language, 8.0, "mother", "the food is ready")
    assert texts(ev) == [
        "making-breakfast/food-ready observed",
        "making-breakfast/pour inferred",
        "making-breakfast ended",
        "having-breakfast activated for mother (?actor = mother)",
        "making-breakfast/robot-serves due: goal for the planner"]
    assert str(ev[1].cd) == "(PTRANS (ACTOR mother) (OBJECT milk) (FROM NIL) (TO glass))"
    assert str(ev[-1].cd) == "(PTRANS (ACTOR robot) (OBJECT food) (FROM kitchen) (TO dining-table))"
    # the glass was never seen, yet the script says it was used, and says it is inferred
    q = language.read("Did the mother use a glass for the milk?").cds[0]
    a = tracker.answer(q)
    assert a.text.startswith("Yes, I think so") and a.basis == "inferred"
    assert tracker.answer(language.read("did the mother take the milk").cds[0]).basis == "observed"
    assert tracker.answer(language.read("did the father take the milk").cds[0]).text.startswith("I have no")
    doing = tracker.answer(language.read("What is the mother doing?").cds[0])
    assert str(doing.cd).startswith("(DOING (ACTOR mother) (SCRIPT having-breakfast)")


def test_spoken_activation_and_robot_goal_when_nobody_commanded_it(tracker: ScriptTracker,
                                                                   language: Language) -> None:
    ev = say(tracker, language, 1.0, "mother", "I will make breakfast")
    assert texts(ev)[0] == "making-breakfast activated for mother (?actor = mother)"
    assert tracker.active["mother"].state("announce").status == "observed"
    # a grasp of something that is not food binds nothing and matches no step
    assert tracker.observe(parse("(GRASP (ACTOR mother) (OBJECT newspaper) (TO mother-hands))"), 2.0) == []
    ev = tracker.observe(parse("(PTRANS (ACTOR mother) (OBJECT food) (FROM kitchen) (TO dining-table))"), 3.0)
    assert "making-breakfast/food-ready observed" in texts(ev)
    goals = tracker.goals(3.0)
    assert [str(g.cd) for g in goals] == ["(PTRANS (ACTOR robot) (OBJECT food) (FROM kitchen) (TO dining-table))"]


def test_actors_have_their_own_scripts(tracker: ScriptTracker, language: Language) -> None:
    tracker.observe(parse("(GRASP (ACTOR mother) (OBJECT milk) (FROM fridge) (TO mother-hands))"), 1.0)
    tracker.observe(parse("(PTRANS (ACTOR father) (OBJECT father) (TO sofa))"), 1.5)
    assert tracker.active["mother"].script.name == "making-breakfast"
    assert tracker.active["father"].script.name == "reading-the-newspaper"
    assert tracker.context("father").name == "reading-the-newspaper"


def test_a_script_is_set_aside_when_stale_or_another_begins(tracker: ScriptTracker, language: Language) -> None:
    """Breakfast begun and left: after STALE_S without a step it is no context and no goal;
    the father reading, then asking for his breakfast: reading is over, breakfast began."""
    say(tracker, language, 1.0, "mother", "I will make breakfast")
    assert tracker.expire(1.0 + STALE_S - 1) == [] and tracker.context("mother").name == "making-breakfast"
    gone = tracker.expire(2.0 + STALE_S)
    assert texts(gone) == ["making-breakfast set aside for mother: none of its steps seen for 15 minutes"]
    assert "mother" not in tracker.active and tracker.context("mother") is None
    tracker.observe(parse("(PTRANS (ACTOR father) (OBJECT father) (TO sofa))"), 2000.0)
    assert tracker.active["father"].script.name == "reading-the-newspaper"
    ev = say(tracker, language, 2010.0, "father", "I will make breakfast")
    assert texts(ev)[:2] == ["reading-the-newspaper set aside for father: making-breakfast began",
                             "making-breakfast activated for father (?actor = father)"]


def test_context_picks_milk_over_mail_and_mail_while_reading(language: Language) -> None:
    nbest = ["robot bring the mail", "robot bring the milk", "robot bring the ink"]
    breakfast = language.choose(nbest, "mother", context_for("making-breakfast", language))
    assert breakfast.chosen.hypothesis == "robot bring the milk"
    assert breakfast.verdicts[0].startswith("passed over: mail is not food or kitchen-tool")
    reading = language.choose(nbest, "father", context_for("reading-the-newspaper", language))
    assert reading.chosen.hypothesis == "robot bring the mail"
    assert language.choose(nbest, "mother").chosen.hypothesis == "robot bring the mail"
    # context reranks, never vetoes: with nothing of breakfast heard, the mail said clearly is kept
    none = language.choose(["robot bring the mail", "robot bring the ink"], "mother",
                           context_for("making-breakfast", language))
    assert none.chosen is not None and none.chosen.hypothesis == "robot bring the mail"
    assert none.verdicts[0].startswith("kept: no hypothesis fits the context better (passed over: mail is not")


def test_cli_understand_with_context(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["understand", "--context", "making-breakfast", "--speaker", "mother", "--explain",
                 "robot bring the mail", "robot bring the milk"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1] == "(ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO mother))"
    assert "unlikely while making breakfast" in out[0]
    assert main(["understand", "--context", "cooking-dinner", "x"]) == 2
    assert "unknown script 'cooking-dinner'" in capsys.readouterr().err


def test_world_answers_where_and_who(tracker: ScriptTracker, language: Language) -> None:
    world = WorldState(at={"newspaper": "coffee-table", "milk": "mother", "mother": "fridge"},
                       room_of={"coffee-table": "living-room", "fridge": "kitchen", "kitchen": "kitchen"},
                       agents=frozenset({"mother", "robot"}))
    where = tracker.answer(language.read("where is the newspaper").cds[0], world)
    assert str(where.cd) == "(LOC (OBJECT newspaper) (AT coffee-table))" and "living room" in where.text
    who = tracker.answer(language.read("who has the milk").cds[0], world)
    assert str(who.cd) == "(POSSESS (OBJECT mother) (VALUE milk))"
    assert tracker.answer(language.read("who is in the kitchen").cds[0], world).text == "In the kitchen: the mother"


@pytest.mark.parametrize("old, new, what", [
    ("* enter [trigger]", "* enter [trigger sometimes]", "unknown step flag 'sometimes'"),
    ("(TO kitchen))\n\n* call-robot", "(TO kitchen)\n\n* call-robot", "expected ')' closing the PTRANS CD"),
    ("likely: food, kitchen-tool", "likely: food, gadgets", "unknown category 'gadgets'"),
    ("(TO glass))", "(TO tumbler-glass))", "unknown word 'tumbler-glass'"),
    ("title: making breakfast", "colour: blue", "unknown header 'colour'"),
    ("where: kitchen", "where: garage", "where: 'garage' is not a room or furniture of the house"),
])
def test_bad_script_names_file_and_line(tmp_path: Path, language: Language, old: str, new: str, what: str) -> None:
    text = data_path("scripts_cd", "making-breakfast.cd").read_text()
    assert old in text
    broken = text.replace(old, new)
    path = tmp_path / "making-breakfast.cd"
    path.write_text(broken)
    first = new.split("\n")[0]
    line = next(i for i, row in enumerate(broken.splitlines(), 1) if first in row)
    if "unknown word" in what:  # reported at the step's header line
        line = max(i for i, row in enumerate(broken.splitlines()[:line], 1) if row.startswith("*"))
    if "closing" in what:  # reported where the CD ran out: the end of its text
        line += 1
    with pytest.raises(VirbotError) as e:
        load_script(path, language)
    assert f"making-breakfast.cd:{line}:" in str(e.value) + ":" and what in str(e.value), str(e.value)


def test_context_knows_the_world_and_who_speaks(language: Language) -> None:
    """Whoever a command hands something to must be in the house; the speaker says "me"."""
    context = replace(context_for("having-breakfast", language), world=load_scene().initial_world(), speaker="mother")
    nbest = ["give the mom the bread", "give the john the bread", "give me the bread"]
    choice = language.choose(nbest, "mother", context)
    assert choice.verdicts[:2] == ("rejected: the mother is speaking, and would say me",
                                   "rejected: the john is not in the house")
    assert choice.chosen is not None and choice.chosen.hypothesis == "give me the bread"
    assert language.choose(["what is the mother doing"], "mother", context).chosen is not None


def test_no_script_activates_from_passing_through_a_room_or_an_unfilled_request(
        tracker: ScriptTracker, language: Language) -> None:
    """Walking through the dining room and the living room is no breakfast and no reading;
    "bring me that" before its gesture names nothing a script is about."""
    for t, room in [(1.0, "dining-room"), (2.0, "living-room"), (3.0, "kitchen")]:
        tracker.observe(parse(f"(PTRANS (ACTOR mother) (OBJECT mother) (TO {room}))"), t)
    assert "mother" not in tracker.active
    say(tracker, language, 4.0, "mother", "bring me that")
    assert "mother" not in tracker.active
    say(tracker, language, 5.0, "mother", "bring me the newspaper")  # a clear sign
    assert tracker.active["mother"].script.name == "reading-the-newspaper"


def test_a_step_implies_the_required_steps_before_it_and_the_end_all(tracker: ScriptTracker) -> None:
    """Seen taking the milk (a required step), she must have gone to the storage and opened
    it, though nobody saw; not the optional call for the robot. The end implies every step."""
    tracker.observe(parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM dining-room) (TO kitchen))"), 1.0)
    ev = tracker.observe(parse("(GRASP (ACTOR mother) (OBJECT milk) (FROM fridge) (TO mother-hands))"), 2.0)
    inferred = {e.data["step"] for e in ev if e.data.get("status") == "inferred"}
    assert {"go-to-storage", "open-door"} <= inferred and "call-robot" not in inferred
    inst = tracker.active["mother"]
    assert inst.state("open-door").status == "inferred" and inst.state("pour").status == "pending"
    tracker.observe(parse("(PTRANS (ACTOR mother) (OBJECT food) (FROM kitchen) (TO dining-table))"), 3.0)
    done = next(i for i in tracker.finished if i.script.name == "making-breakfast")
    assert done.state("pour").status == "inferred"


def test_an_optional_end_still_implies_the_whole_script(tracker: ScriptTracker) -> None:
    """Putting the newspaper down ends reading it, an optional step: the reading nobody saw
    is inferred all the same (an end implies every required step), not the tv."""
    tracker.observe(parse("(PTRANS (ACTOR father) (OBJECT father) (TO sofa))"), 1.0)
    tracker.observe(parse("(SPEAK (ACTOR father) (OBJECT (ATRANS (ACTOR robot) (OBJECT newspaper) (TO father))) "
                          "(TO robot))"), 2.0)
    ev = tracker.observe(parse("(PTRANS (ACTOR father) (OBJECT newspaper) (TO coffee-table))"), 3.0)
    assert "reading-the-newspaper/read inferred" in texts(ev) and "reading-the-newspaper ended" in texts(ev)
    assert not any("/tv " in t for t in texts(ev))
