"""The house as data: everything the vocabulary names is placed, the map is whole, and
mistakes in the scene file come back as file:line."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

from virbot_vr.core.errors import VirbotError
from virbot_vr.core.vocabulary import load_vocabulary
from virbot_vr.house.loader import load_scene
from virbot_vr.house.scene import Scene

KITCHEN = Path(__file__).resolve().parents[2] / "scenes" / "kitchen"


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


def test_every_vocabulary_thing_is_placed(scene: Scene) -> None:
    vocab = load_vocabulary()
    assert {e.name for e in vocab.of_kind("furniture")} == set(scene.furniture)
    assert {e.name for e in vocab.of_kind("object")} == set(scene.objects)
    assert {e.name for e in vocab.of_kind("room")} == {r.name for r in scene.rooms}


def test_kinds_apart_from_instances(scene: Scene) -> None:
    assert scene.objects["milk"].kind.name == "milk-carton"
    assert scene.objects["milk"].kind.mass == 1.0
    assert scene.furniture["shelf"].kind.name == "bookcase"
    for name in ("fridge", "cupboard"):
        door = scene.furniture[name].kind.door
        assert door is not None and door.max_angle > math.radians(80)


def test_objects_rest_where_the_file_says(scene: Scene) -> None:
    for name, obj in scene.objects.items():
        assert scene.support_at(obj.pose.p) == obj.support, name
        assert scene.room_at(*obj.pose.p[:2]) == scene.furniture[obj.support].room, name


def test_initial_state(scene: Scene) -> None:
    def room(agent: str) -> str:
        return scene.places[scene.start[agent].at].room
    assert room("robot") == "bedroom"
    assert scene.start["father"].at == "sofa" and scene.start["father"].seated
    assert room("mother") == "kitchen"
    for name in ("newspaper", "mail"):
        assert scene.objects[name].room == "living-room"
    for name in ("milk", "eggs"):
        assert scene.objects[name].support == "fridge" and scene.objects[name].inside


def test_place_graph_covers_rooms_and_stops(scene: Scene) -> None:
    stops = {p.stop for p in scene.places.values() if p.stop}
    assert stops == set(scene.furniture)
    for r in scene.rooms:
        assert any(p.room == r.name and not p.stop for p in scene.places.values())
    # The paper's figure 2 path: from the bedroom to the kitchen.
    path = scene.path("bedroom", "kitchen")
    assert path[0] == "bedroom" and path[-1] == "kitchen" and "dining-room" in path
    for a, b, length in scene.edges:
        assert length == pytest.approx(math.dist(scene.places[a].xy, scene.places[b].xy), abs=1e-3)


def test_room_of_a_point(scene: Scene) -> None:
    assert scene.room_at(1.0, 6.0) == "kitchen"
    assert scene.room_at(4.0, 1.0) == "living-room"
    assert scene.room_at(-1.0, 1.0) == ""


def test_door_geometry_round_trips(scene: Scene) -> None:
    fridge = scene.furniture["fridge"]
    for angle in (0.0, 0.5, 1.2):
        assert fridge.door_angle_of(fridge.handle_point(angle)) == pytest.approx(angle, abs=1e-6)


def _broken_copy(tmp_path: Path, old: str, new: str) -> Path:
    for f in ("scene.toml", "vocabulary.toml"):
        shutil.copy(KITCHEN / f, tmp_path / f)
    path = tmp_path / "scene.toml"
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("old, new, message, line_has", [
    ('milk      = { kind = "milk-carton"', 'milk      = { kind = "milk-jug"', "unknown kind 'milk-jug'", "milk-jug"),
    ('fridge        = { kind = "fridge",        room = "kitchen",     at = [0.42, 7.60]',
     'fridge        = { kind = "fridge",        room = "kitchen",     at = [5.42, 7.60]', "not inside the kitchen",
     "5.42"),
    ('["bedroom", "bed"], ["bedroom", "nightstand"],',
     '["bedroom", "bed"], ["bedroom", "nightstand"], ["bed", "attic"],',
     "unknown place 'attic'", "edges"),
    ('shape = "table"', 'shape = "trestle"', "unknown shape 'trestle'", "[kinds.kitchen-table]"),
    ('mother = { eye_height = 1.60', 'mother = { eye_height = -1.60', "eye_height must be a positive number",
     "mother"),
    ('in = "fridge",   shelf = 2, at = [0.24', 'in = "fridge",   shelf = "two", at = [0.24',
     "shelf must be a whole number from 0 to 3 (fridge has 4)", "milk"),
    ('in = "fridge",   shelf = 2, at = [0.24', 'in = "sofa", at = [0.24', "sofa has no shelves", "milk"),
])
def test_scene_mistakes_name_file_and_line(tmp_path: Path, old: str, new: str, message: str, line_has: str) -> None:
    path = _broken_copy(tmp_path, old, new)
    with pytest.raises(VirbotError) as err:
        load_scene(path)
    e = err.value
    assert message in e.message
    assert e.source and e.source.endswith("scene.toml")
    assert e.line is not None
    assert line_has in path.read_text().splitlines()[e.line - 1]
