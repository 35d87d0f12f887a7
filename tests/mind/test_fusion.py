"""Fusion through the real CLIPS engine: the paper's "put the newspaper over there", the time
window, competing targets, pronouns, FROM from the world; and the guarded rule loader."""

from __future__ import annotations

from pathlib import Path

import pytest

from virbot_vr.cli import main
from virbot_vr.core.cd import parse
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.world import WorldState
from virbot_vr.language.understanding import Language
from virbot_vr.mind.fusion import Fusion, Timed
from virbot_vr.mind.rulebase import RuleBase

WORLD = WorldState(
    at={"newspaper": "sofa", "mail": "coffee-table", "cup": "counter", "glass": "counter",
        "robot": "bed", "father": "sofa", "mother": "counter"},
    room_of={"sofa": "living-room", "coffee-table": "living-room", "counter": "kitchen", "bed": "bedroom"},
    agents=frozenset({"robot", "father", "mother"}))


@pytest.fixture(scope="module")
def fusion(language: Language) -> Fusion:
    return Fusion(language.vocabulary)


def point(t: float, target: str, who: str = "mother") -> Timed:
    return Timed(t, parse(f"(ATTEND (ACTOR {who}) (OBJECT hand) (FROM NIL) (TO {target}))"))


def fuse(fusion: Fusion, language: Language, said: str, gestures=(), mentioned=(), t=10.0, end=11.5):
    command = language.read(said, "mother").cds[0]
    return fusion.fuse(command, t, end, "mother", list(gestures), WORLD, list(mentioned))


def test_the_papers_put_that_there(fusion: Fusion, language: Language) -> None:
    fused = fuse(fusion, language, "Put the newspaper over there", [point(11.0, "coffee-table")])
    assert str(fused.cd) == "(PTRANS (ACTOR robot) (OBJECT newspaper) (FROM sofa) (TO coffee-table))"
    assert fused.filled == (("from", "sofa", "world"), ("to", "coffee-table", "pointing"))


@pytest.mark.parametrize("when", [7.5, 10.5, 13.0])  # before, during and just after the words
def test_pointing_before_during_after_counts(fusion: Fusion, language: Language, when: float) -> None:
    assert fuse(fusion, language, "bring me that", [point(when, "cup")]).cd == parse(
        "(ATRANS (ACTOR robot) (OBJECT cup) (FROM counter) (TO mother))")


@pytest.mark.parametrize("when", [6.0, 14.0])  # outside the rule file's window (3 s before, 2 s after)
def test_pointing_too_far_in_time_does_not(fusion: Fusion, language: Language, when: float) -> None:
    fused = fuse(fusion, language, "bring me that", [point(when, "cup")])
    assert fused.asked and fused.cd.primitive == "SPEAK"


def test_go_there_and_put_that_there_fill_to_and_object(fusion: Fusion, language: Language) -> None:
    assert str(fuse(fusion, language, "go there", [point(10.2, "kitchen")]).cd) == \
        "(PTRANS (ACTOR robot) (OBJECT robot) (FROM bed) (TO kitchen))"
    both = fuse(fusion, language, "put that there", [point(10.1, "mail"), point(11.2, "dining-table")])
    assert str(both.cd) == "(PTRANS (ACTOR robot) (OBJECT mail) (FROM coffee-table) (TO dining-table))"


def test_someone_elses_pointing_does_not_count(fusion: Fusion, language: Language) -> None:
    assert fuse(fusion, language, "bring me that", [point(10.5, "cup", who="father")]).asked


def test_two_targets_make_the_robot_ask(fusion: Fusion, language: Language) -> None:
    fused = fuse(fusion, language, "bring me that", [point(10.2, "cup"), point(11.0, "glass")])
    assert fused.asked
    text = str(fused.cd.get("OBJECT"))
    assert "Which one" in text and "cup" in text and "glass" in text and fused.cd.get("TO") == "mother"
    # the same target pointed at twice is no competition
    assert not fuse(fusion, language, "bring me that", [point(10.2, "cup"), point(11.0, "cup")]).asked


def test_one_gesture_between_two_close_things_asks(fusion: Fusion, language: Language) -> None:
    """A gesture's candidates are weighed by the role the slot needs: the table under the cup
    is no rival for "bring me that"; a glass nearly as likely as the cup is."""
    def gesture(*meant: tuple[str, float]) -> Timed:
        return Timed(10.5, parse(f"(ATTEND (ACTOR mother) (OBJECT hand) (TO {meant[0][0]}))"), meant)
    close = fuse(fusion, language, "bring me that", [gesture(("counter", 1.0), ("cup", 0.9), ("glass", 0.8))])
    assert close.asked and str(close.cd.get("OBJECT")) == "\"Which one do you mean, the cup or the glass?\""
    clear = fuse(fusion, language, "bring me that", [gesture(("counter", 1.0), ("cup", 0.9), ("glass", 0.2))])
    assert not clear.asked and clear.cd.get("OBJECT") == "cup"
    there = fuse(fusion, language, "put the mail there", [gesture(("cup", 1.0), ("counter", 1.0), ("sink", 0.5))])
    assert there.asked and "the counter or the sink" in str(there.cd.get("OBJECT"))
    assert fuse(fusion, language, "put the mail there",
                [gesture(("cup", 1.0), ("counter", 1.0), ("sink", 0.2))]).cd.get("TO") == "counter"


def _shown(*meant: tuple[str, float]) -> Timed:
    return Timed(10.5, parse(f"(ATTEND (ACTOR mother) (OBJECT hand) (TO {meant[0][0]}))"), meant)


def test_what_is_that_asks_about_whatever_is_shown(fusion: Fusion, language: Language) -> None:
    """A furniture item, a thing or a person: any of them may be what "that" is; the cup on
    the counter and the counter, both as likely, make the robot ask."""
    assert fuse(fusion, language, "what is that", [_shown(("fridge", 1.0), ("cup", 0.1))]).cd.get("OBJECT") == "fridge"
    assert fuse(fusion, language, "what is that", [_shown(("cup", 1.0), ("counter", 0.2))]).cd.get("OBJECT") == "cup"
    both = fuse(fusion, language, "what is that", [_shown(("counter", 1.0), ("cup", 0.8))])
    assert both.asked and "the counter or the cup" in str(both.cd.get("OBJECT"))


def test_a_chair_is_moved_and_also_gone_to(fusion: Fusion, language: Language) -> None:
    go = fuse(fusion, language, "go there", [_shown(("chair", 1.0), ("dining-table", 0.1))])
    assert go.cd.get("TO") == "chair"
    assert fuse(fusion, language, "bring me that", [_shown(("chair", 1.0), ("dining-table", 0.1))]).cd.get(
        "OBJECT") == "chair"


def test_the_room_around_a_furniture_item_is_no_other_place(fusion: Fusion, language: Language) -> None:
    """'go there' at the kitchen floor by the counter: the counter, not "the counter or the
    kitchen?"; a room far likelier than anything in it is the room."""
    world = WorldState(at=WORLD.at, room_of={**WORLD.room_of, "stove": "kitchen"}, agents=WORLD.agents)
    command = language.read("go there", "mother").cds[0]
    near = fusion.fuse(command, 10.0, 11.0, "mother", [_shown(("kitchen", 0.3), ("counter", 0.5))], world)
    assert not near.asked and near.cd.get("TO") == "counter"
    floor = fusion.fuse(command, 10.0, 11.0, "mother", [_shown(("kitchen", 0.3), ("counter", 0.05))], world)
    assert floor.cd.get("TO") == "kitchen"
    two = fusion.fuse(command, 10.0, 11.0, "mother", [_shown(("kitchen", 0.3), ("counter", 0.5), ("stove", 0.45))],
                      world)
    assert two.asked and "the counter or the stove" in str(two.cd.get("OBJECT"))


def test_pronoun_refers_to_what_was_said_last(fusion: Fusion, language: Language) -> None:
    said = [Timed(2.0, parse("(GRASP (ACTOR robot) (OBJECT glass))")),
            Timed(5.0, parse("(ATRANS (ACTOR robot) (OBJECT cup) (TO mother))"))]
    fused = fuse(fusion, language, "bring it", mentioned=said)
    assert fused.cd.get("OBJECT") == "cup" and ("object", "cup", "mentioned") in fused.filled
    # pointing outranks what was said
    assert fuse(fusion, language, "bring it", [point(10.5, "glass")], said).cd.get("OBJECT") == "glass"


def test_nothing_fits_asks_where(fusion: Fusion, language: Language) -> None:
    fused = fuse(fusion, language, "go there")
    assert fused.asked and "Where" in str(fused.cd.get("OBJECT"))


def test_complete_commands_only_get_from(fusion: Fusion, language: Language) -> None:
    fused = fuse(fusion, language, "Robot, go to the kitchen")
    assert str(fused.cd) == "(PTRANS (ACTOR robot) (OBJECT robot) (FROM bed) (TO kitchen))"


# -------------------------------------------------------------------- rule files are code

@pytest.mark.parametrize("text, line, name", [
    ('(defrule r (a) => (system "rm -rf /"))', 1, "system"),
    ('; a comment (system)\n(defrule r (a)\n  =>\n  (open "/etc/passwd" f "r"))', 4, "open"),
    ('(defrule r (a) => (remove "x"))', 1, "remove"),
    ('(defrule r (a) => (rename "x" "y"))', 1, "rename"),
    ('(defrule r (a) => (load "/tmp/evil.clp"))', 1, "load"),
    ('(defrule r (a) => (batch* "x.bat"))', 1, "batch*"),
    ('(defrule r (a) => (eval "(system ls)"))', 1, "eval"),
    ('(defrule r (a) => (funcall (sym-cat sys tem) "touch x"))', 1, "funcall"),
    ('(defrule r (a) => (\n  system "touch x"))', 2, "system"),
    ('(defrule r (a) => (printout t "a\n" (system "touch x")))', 2, "system"),
    ('(defrule r (a) => (printout t "\\"" (system "x")))', 1, "system"),  # an escaped quote
    ('(defmethod system ((?c STRING)) (call-next-method))', 1, "call-next-method"),
    ('(defrule r (a) => (call-specific-method system 1 "touch x"))', 1, "call-specific-method"),
    ('(defrule r (a) => (with-open-file ("x" f "w") (printout f "hi")))', 1, "with-open-file"),
    ('(defrule r (a) => (bsave-facts "x" local))', 1, "bsave-facts"),
    ('(defrule r (a) => (chdir "/tmp"))', 1, "chdir"),
])
def test_rule_files_may_not_reach_outside(tmp_path: Path, text: str, line: int, name: str) -> None:
    path = tmp_path / "evil.clp"
    path.write_text(text)
    with pytest.raises(VirbotError) as e:
        RuleBase([path])
    assert f"evil.clp:{line}:" in str(e.value) and repr(name) in str(e.value)


def test_forbidden_names_inside_strings_and_comments_are_fine(tmp_path: Path) -> None:
    path = tmp_path / "ok.clp"
    path.write_text('(defrule r "do not (system) me" (a) => (assert (b))) ; (remove)\n')
    assert RuleBase([path]).sources == [str(path)]


def test_rules_that_never_stop_end_with_an_error(tmp_path: Path) -> None:
    path = tmp_path / "loop.clp"
    path.write_text("(deftemplate cnt (slot n))\n(deffacts zero (cnt (n 0)))\n"
                    "(defrule more (cnt (n ?n)) => (assert (cnt (n (+ ?n 1)))))\n")
    rules = RuleBase([path])
    rules.reset()
    with pytest.raises(VirbotError, match=r"loop\.clp: the rules fired 1000 times and would go on"):
        rules.run(1000)


def test_rule_files_without_a_template_the_code_needs(tmp_path: Path) -> None:
    path = tmp_path / "empty.clp"
    path.write_text("; nothing here\n")
    with pytest.raises(VirbotError, match=r"empty\.clp: the rule files define no template 'question'"):
        RuleBase([path]).facts("question")


def test_clips_syntax_errors_are_one_line_with_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.clp"
    path.write_text("(deftemplate t (slot a))\n\n(defrule broken (t (a ?x) => (assert (b))\n")
    with pytest.raises(VirbotError) as e:
        RuleBase([path])
    assert str(e.value).startswith(f"{path}") and "CLIPS" in str(e.value)


def test_a_python_error_inside_a_rule_is_not_swallowed(tmp_path: Path) -> None:
    path = tmp_path / "calls.clp"
    path.write_text("(deftemplate go)\n(defrule r (go) => (assert (got (plan-path kitchen nowhere))))\n")

    def plan_path(a: str, b: str) -> str:
        raise VirbotError(f"no path from {a} to {b}")

    rb = RuleBase([path], {"plan-path": plan_path})
    rb.reset()
    rb.assert_fact("go")
    with pytest.raises(VirbotError, match="no path from kitchen to nowhere"):
        rb.run()


def test_check_covers_rules_and_scripts(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check"]) == 0
    out = capsys.readouterr().out
    assert "no problems" in out


def test_virbot_eval_fusion_prints_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", "fusion", "--seconds", "0.2", "--passes", "2"]) == 0
    out = capsys.readouterr().out
    assert "CDs fused/s" in out and "(FROM shelf) (TO coffee-table)" in out


def test_an_answer_to_the_robots_question_fills_the_slot_of_its_role(fusion: Fusion, language: Language) -> None:
    """"Which one, the cup or the glass?" "The glass.": said, so it beats the gestures; a name
    of another role (a place for "bring me that") fills nothing, and the robot asks again."""
    both = [point(10.5, "cup"), point(10.6, "glass")]
    command = language.read("bring me that", "mother").cds[0]
    answered = fusion.fuse(command, 10.0, 11.5, "mother", both, WORLD, answer="glass")
    assert answered.cd.get("OBJECT") == "glass" and ("object", "glass", "answer") in answered.filled
    assert fusion.fuse(command, 10.0, 11.5, "mother", both, WORLD, answer="kitchen").asked
    put = language.read("put the mail there", "mother").cds[0]
    assert fusion.fuse(put, 10.0, 11.5, "mother", [], WORLD, answer="sofa").cd.get("TO") == "sofa"


def test_this_is_the_thing_in_the_speakers_hand(fusion: Fusion, language: Language) -> None:
    holding = WorldState({**WORLD.at, "mail": "mother"}, WORLD.room_of, WORLD.agents)
    command = language.read("take this to the kitchen", "mother").cds[0]
    fused = fusion.fuse(command, 10.0, 11.5, "mother", [point(10.5, "cup")], holding, deixis="this")
    assert fused.cd.get("OBJECT") == "mail" and ("object", "mail", "held") in fused.filled
    # "that" is what the finger shows; and nobody brings a person what they hold already
    assert fusion.fuse(command, 10.0, 11.5, "mother", [point(10.5, "cup")], holding).cd.get("OBJECT") == "cup"
    bring = language.read("bring me this", "mother").cds[0]
    brought = fusion.fuse(bring, 10.0, 11.5, "mother", [point(10.5, "cup")], holding, deixis="this")
    assert brought.cd.get("OBJECT") == "cup"


def test_a_stop_takes_no_object_from_what_was_said(fusion: Fusion, language: Language) -> None:
    said = [Timed(5.0, parse("(ATRANS (ACTOR robot) (OBJECT cup) (TO mother))"))]
    fused = fusion.fuse(language.read("stop", "mother").cds[0], 10.0, 10.5, "mother", [], WORLD, said)
    assert str(fused.cd) == "(STOP (ACTOR robot))" and not fused.filled


def test_a_hand_over_to_nobody_shown_asks_who(fusion: Fusion, language: Language) -> None:
    fused = fuse(fusion, language, "give him the newspaper")
    assert fused.asked and str(fused.cd.get("OBJECT")) == '"Who do you mean? Please point at them."'
    assert fuse(fusion, language, "give him the newspaper", [point(10.5, "father")]).cd.get("TO") == "father"


@pytest.mark.parametrize("said", ["tell the father that breakfast is ready",
                                  "how many plates are on the kitchen table"])
def test_words_or_a_question_in_a_slot_are_no_gap_for_it_to_fill(fusion: Fusion, language: Language,
                                                                   said: str) -> None:
    """A message's quote, a count's ANSWER: said, so nothing mentioned before replaces them."""
    mentioned = [Timed(5.0, parse("(ATRANS (ACTOR robot) (OBJECT cup) (TO mother))"))]
    for command in language.read(said, "mother").cds:
        fused = fusion.fuse(command, 10.0, 11.5, "mother", [], WORLD, mentioned)
        assert fused.cd.get("OBJECT") == command.get("OBJECT") or command.get("OBJECT") == "NIL", fused


def test_that_is_what_was_shown_it_what_was_said(fusion: Fusion, language: Language) -> None:
    """With nothing pointed at, "bring me it" takes the cup said before; "bring me that" asks."""
    said = [Timed(5.0, parse("(ATRANS (ACTOR robot) (OBJECT cup) (TO mother))"))]
    command = language.read("bring me that", "mother").cds[0]
    assert fusion.fuse(command, 10.0, 11.5, "mother", [], WORLD, said, deixis="it").cd.get("OBJECT") == "cup"
    assert fusion.fuse(command, 10.0, 11.5, "mother", [], WORLD, said, deixis="that").asked
