"""English number, decided in one place: plurals the lexicon reads, singulars the GPSR
loader adds, and "is" or "are" in every sentence about a thing."""

from __future__ import annotations

import pytest

from virbot_vr.core.english import Number, be, is_plural, number, plural, singular


@pytest.mark.parametrize(("one", "many"), [("plate", "plates"), ("knife", "knives"), ("glass", "glasses"),
                                           ("dish", "dishes"), ("box", "boxes"), ("candy", "candies"),
                                           ("key", "keys"), ("coffee table", "coffee tables")])
def test_plural_of_the_last_word(one: str, many: str) -> None:
    assert plural(one) == many


@pytest.mark.parametrize(("name", "verb"), [("eggs", "are"), ("keys", "are"), ("onions", "are"),
                                            ("glass", "is"), ("milk", "is"), ("car-keys", "are"),
                                            ("newspaper", "is"), ("s", "is")])
def test_be_agrees_with_the_name(name: str, verb: str) -> None:
    assert be(name) == verb
    assert is_plural(name) == (verb == "are")
    assert number(name) == (Number.PLURAL if verb == "are" else Number.SINGULAR)


def test_singular_undoes_a_regular_plural_and_keeps_a_singular() -> None:
    assert singular("drinks") == "drink" and singular("snacks") == "snack"
    assert singular("glass") == "glass" and singular("cutlery") == "cutlery"
    assert all(singular(plural(w)) == w for w in ("drink", "plate", "cup"))


def test_in_a_cabinet_or_a_room_on_other_furniture() -> None:
    from virbot_vr.core.english import at_place
    from virbot_vr.core.world import WorldState

    world = WorldState(room_of={"fridge": "kitchen", "counter": "kitchen", "kitchen": "kitchen"},
                       doors=frozenset({"fridge"}))
    assert [at_place(p, world) for p in ("fridge", "counter", "kitchen")] == \
        ["in the fridge", "on the counter", "in the kitchen"]
