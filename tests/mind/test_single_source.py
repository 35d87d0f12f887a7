"""Each fact about a thing told once: its role (what a command does with it), its number
(is or are), where it is said to be, and the place node it stands for; language, fusion,
the scripts and the planner's rules all receive them from that one source."""

from __future__ import annotations

import re
from dataclasses import replace

import pytest

from virbot_vr.body.robot import place_nodes, planner_for
from virbot_vr.core.cd import parse
from virbot_vr.core.english import be, where_is
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import data_path
from virbot_vr.core.vocabulary import Kind, Role
from virbot_vr.core.world import WorldState
from virbot_vr.house.loader import load_scene
from virbot_vr.house.scene import Scene
from virbot_vr.language.understanding import Language
from virbot_vr.mind.fusion import Fusion
from virbot_vr.mind.planner import Outcome, Planner, Status
from virbot_vr.mind.scripts import ScriptTracker


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def planner(scene: Scene, language: Language) -> Planner:
    return planner_for(scene, language.vocabulary)


def test_kind_is_the_entry_and_role_what_a_command_does_with_it(language: Language) -> None:
    vocab = language.vocabulary
    assert vocab.kind("chair") == Kind.FURNITURE and vocab.role("chair") == Role.OBJECT  # movable
    assert vocab.kind("sofa") == Kind.FURNITURE and vocab.role("sofa") == Role.PLACE
    assert vocab.kind("robot") == Kind.ROBOT and vocab.role("robot") == Role.PERSON
    assert vocab.role("kitchen") == Role.PLACE and vocab.role("milk") == Role.OBJECT
    assert vocab.kind("nothing-here") is None and vocab.role("nothing-here") is None


def test_language_fills_slots_by_the_vocabulary_role(language: Language) -> None:
    """A movable chair is what "push" moves; the sofa is where the robot goes."""
    push = language.read("robot push the chair").cds
    assert push and all(cd.get("OBJECT") == "chair" or cd.get("TO") == "chair" for cd in push)
    for entry in language.vocabulary:
        _, role = language._mention(language.tokens(entry.name.replace("-", " ").split())[0], "user", None)
        assert role == entry.role, entry.name


def test_fusion_and_the_planner_receive_the_same_roles(language: Language, planner: Planner, scene: Scene) -> None:
    fusion = Fusion(language.vocabulary)
    planner._assert_world(scene.initial_world())
    facts = {f["name"]: f for f in planner.rules.facts("is")}
    for entry in language.vocabulary:
        assert fusion.role(entry.name) == entry.role.value == facts[entry.name]["role"], entry.name
        assert facts[entry.name]["kind"] == entry.kind.value


def test_the_rules_say_is_or_are_as_english_does(planner: Planner, scene: Scene) -> None:
    planner.rules.reset()
    planner._assert_world(scene.initial_world())
    for name in ("eggs", "keys", "glass", "milk", "onions", "newspaper"):
        assert planner.rules.call("be", name) == be(name), name
    assert planner.rules.call("be", "something-unnamed") == "is"


def test_place_resolution_has_one_source(scene: Scene, planner: Planner) -> None:
    """The rules' (place-node X) is core.world.resolve over the body's table: a furniture
    item's stop, a room's own node, and for a thing that of its furniture or its holder."""
    world = scene.initial_world().moved("keys", "father")
    planner.model = world
    nodes = place_nodes(scene)
    assert planner.locate == nodes
    sofa_stop = next(p.name for p in scene.places.values() if p.stop == "sofa")
    assert world.place_node("sofa", nodes) == sofa_stop
    assert world.place_node("kitchen", nodes) == "kitchen"
    assert world.place_node("keys", nodes) == world.place_node("father", nodes) == world.at["father"]
    assert world.place_node("nothing-here", nodes) is None
    planner.rules.reset()
    for name in ("sofa", "kitchen", "keys", "father", "milk", "nothing-here"):
        assert planner.rules.call("place-node", name) == (world.place_node(name, nodes) or "nil"), name
    assert world.room("keys") == world.room("father") == scene.room_of[world.at["father"]]


def test_every_status_the_rules_give_or_match_is_a_planner_status() -> None:
    """The rules end goals and react to outcomes by the enum's values, and nothing else."""
    text = (data_path("rules") / "planner.clp").read_text()
    words = set(re.findall(r"\(why ([a-z][a-z-]*)\)", text))
    assert words and words <= {s.value for s in Status}
    assert Status.of("blocked", "rules") is Status.BLOCKED and Outcome(Status.OK).ok
    assert not Outcome(Status.NOT_THERE).ok
    with pytest.raises(VirbotError, match="'got-there', not a planner status"):
        Status.of("got-there", "rules/planner.clp")


class _StillBody:
    """A body that stands still in a fixed world: a where-is goal needs no action."""

    def __init__(self, world: WorldState) -> None:
        self.state = world

    def begin(self, op: str, obj: str, from_: str, to: str) -> Outcome | None:
        return Outcome(Status.UNKNOWN_PLACE)

    def update(self, dt: float) -> Outcome | None:
        return None

    def world(self) -> WorldState:
        return self.state


@pytest.mark.parametrize("thing", ["keys", "eggs", "newspaper", "milk", "pizza"])
def test_where_is_is_one_sentence_through_the_planner_and_the_question(
        thing: str, scene: Scene, planner: Planner, language: Language) -> None:
    """The planner's rules and a question's answer say the same words, plural or not (the
    rules used to say "The keys is at the shelf."), held or not, known or not."""
    world = scene.initial_world().moved("milk", "mother")
    world = replace(world, at={k: v for k, v in world.at.items() if k != "pizza"})
    run = planner.start(parse(f"(LOC (OBJECT {thing}) (AT ?))"), _StillBody(world))
    said = [e.text for e in run.advance(0.0, 0.0) if e.source == "say"]
    question = ScriptTracker({}, language).answer(parse(f"(LOC (OBJECT {thing}) (AT ?))"), world)
    assert said == [where_is(thing, world) + "."] == [question.text + "."]
    assert run.status is (Status.ANSWERED if thing != "pizza" else Status.UNKNOWN)
    if thing in ("keys", "eggs"):
        assert f"The {thing} are " in said[0]
