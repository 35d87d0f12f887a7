"""The CD core: the paper's notation read and printed, matching and unification."""

from __future__ import annotations

import pytest

from virbot_vr.core.cd import CD, NIL, Quote, match, parse, parse_all, substitute, unify, variables
from virbot_vr.core.errors import VirbotError

PAPER = [
    "(PTRANS (ACTOR NIL) (OBJECT NIL) (FROM NIL) (TO NIL))",
    "(PTRANS (ACTOR robot) (OBJECT robot) (FROM living-room) (TO kitchen))",
    "(ATRANS (ACTOR john) (OBJECT book) (FROM john) (TO mary))",
    "(POSSESS (OBJECT mary) (VALUE book))",
    "(ATTEND (ACTOR user) (OBJECT hand) (FROM NIL) (TO table-top))",
    "(ATRANS (ACTOR robot) (OBJECT newspaper) (TO father) (FROM newspaper's-place))",
    "(GRASP (ACTOR robot) (OBJECT newspaper) (TO robot's-hand) (FROM newspaper's-place))",
    '(SPEAK (ACTOR ?actor) (OBJECT "Robot come to the kitchen") (TO robot))',
    "(PROPEL (ACTOR ?actor) (OBJECT ?fridge's-handle) (FROM ?actor-hands))",
    "(LOC (OBJECT newspaper) (AT ?))",
    "(SPEAK (ACTOR robot) (OBJECT (PTRANS (ACTOR robot) (OBJECT robot) (TO kitchen))) (TO mother))",
]


@pytest.mark.parametrize("text", PAPER)
def test_round_trip(text: str) -> None:
    assert str(parse(text)) == text


def test_spacing_and_case_are_canonicalised() -> None:
    cd = parse("( ptrans\n  (actor robot)   (to kitchen) ) ; a comment")
    assert str(cd) == "(PTRANS (ACTOR robot) (TO kitchen))"
    assert parse('(SPEAK (OBJECT “Robot come to the kitchen”))').get("OBJECT") == Quote("Robot come to the kitchen")


def test_slots_read_nil_when_absent_and_equality_ignores_order_and_nil() -> None:
    a = parse("(ATRANS (ACTOR robot) (OBJECT newspaper) (TO father) (FROM NIL))")
    b = CD.of("ATRANS", actor="robot", object="newspaper", from_=NIL, to="father")
    assert a == b and hash(a) == hash(b)
    assert a.get("FROM") == NIL and a.get("INSTRUMENT") == NIL
    assert a.nil_slots() == ("FROM",)
    assert a != parse("(ATRANS (ACTOR robot) (OBJECT newspaper) (TO mother))")


@pytest.mark.parametrize("text, where, what", [
    ("(PTRANS (ACTOR robot) (OBJ x))", ":1:24:", "PTRANS has no slot 'OBJ'"),
    ("(PTRANS (ACTOR robot)", ":1:22:", "expected ')' closing the PTRANS CD"),
    ("(FLY (ACTOR robot))", ":1:2:", "unknown CD primitive 'FLY'"),
    ('(SPEAK (OBJECT "unfinished))', ":1:16:", "unterminated quote"),
    ("(PTRANS (ACTOR robot) (ACTOR mother))", ":1:24:", "slot ACTOR given twice"),
    ("(PTRANS\n  (TO ))", ":2:7:", "expected a slot filler"),
    ("PTRANS (ACTOR robot)", ":1:1:", "expected '(' opening a CD"),
    ("(PTRANS (ACTOR robot)))", ":1:23:", "expected '(' opening a CD, found ')'"),
])
def test_malformed_text_names_the_position(text: str, where: str, what: str) -> None:
    with pytest.raises(VirbotError) as e:
        parse_all(text, "steps.cd")
    assert str(e.value).startswith("steps.cd" + where) and what in str(e.value)


def test_match_binds_variables_consistently() -> None:
    step = parse("(PTRANS (ACTOR ?actor) (OBJECT ?actor) (FROM ?actor's-place) (TO kitchen))")
    seen = parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM hallway) (TO kitchen))")
    assert match(step, seen) == {"?actor": "mother", "?actor's-place": "hallway"}
    # a FROM nobody saw leaves its variable unbound
    assert match(step, parse("(PTRANS (ACTOR mother) (OBJECT mother) (TO kitchen))")) == {"?actor": "mother"}
    # ?actor cannot be two people at once, nor bind against earlier bindings
    assert match(step, parse("(PTRANS (ACTOR mother) (OBJECT father) (TO kitchen))")) is None
    assert match(step, seen, {"?actor": "father"}) is None
    assert match(step, parse("(PTRANS (ACTOR mother) (OBJECT mother) (TO bedroom))")) is None
    assert match(step, parse("(ATRANS (ACTOR mother) (OBJECT mother) (TO kitchen))")) is None


def test_match_inside_quotes_and_nested_cds() -> None:
    pattern = parse('(SPEAK (ACTOR ?actor) (OBJECT "Robot bring the ?object") (TO robot))')
    said = parse('(SPEAK (ACTOR mother) (OBJECT "robot, bring the milk") (TO robot))')
    assert match(pattern, said) == {"?actor": "mother", "?object": "milk"}
    assert match(pattern, parse('(SPEAK (ACTOR mother) (OBJECT "the food is ready"))')) is None
    nested = parse("(SPEAK (ACTOR robot) (OBJECT (LOC (OBJECT ?x) (AT ?where))))")
    assert match(nested, parse("(SPEAK (ACTOR robot) (OBJECT (LOC (OBJECT milk) (AT fridge))))")) == {
        "?x": "milk", "?where": "fridge"}


def test_unify_fills_nil_slots_from_either_side() -> None:
    speech = parse("(PTRANS (ACTOR robot) (OBJECT newspaper) (FROM floor) (TO NIL))")
    gesture_target = parse("(PTRANS (ACTOR robot) (OBJECT ?what) (TO table-top))")
    b = unify(speech, gesture_target)
    assert b == {"?what": "newspaper"}
    assert unify(speech, parse("(PTRANS (ACTOR mother))")) is None


def test_substitute_and_variables() -> None:
    step = parse('(SPEAK (ACTOR ?actor) (OBJECT "Robot bring the ?object") (TO robot))')
    assert variables(step) == {"?actor", "?object"}
    done = substitute(step, {"?actor": "mother", "?object": "milk"})
    assert str(done) == '(SPEAK (ACTOR mother) (OBJECT "Robot bring the milk") (TO robot))'
    assert variables(done) == set()


def test_json_form() -> None:
    cd = parse('(SPEAK (ACTOR robot) (OBJECT "hi") (TO mother))')
    assert cd.to_json() == {"primitive": "SPEAK", "ACTOR": "robot", "OBJECT": {"quote": "hi"}, "TO": "mother"}


def test_cds_nested_too_deep_are_a_mistake_not_a_crash() -> None:
    from virbot_vr.core.cd import MAX_DEPTH

    def nested(n: int) -> str:
        return "(MTRANS (OBJECT " * n + "x" + "))" * n

    assert parse(nested(MAX_DEPTH), "deep.cd").primitive == "MTRANS"
    with pytest.raises(VirbotError, match=rf"^deep\.cd:1:\d+: CDs nested more than {MAX_DEPTH} deep"):
        parse(nested(3000), "deep.cd")
