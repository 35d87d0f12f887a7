"""An imported arena is a SAPIEN scene: `virbot import-arena` lays the project's own arena
(Tlalpan2026) out from its layout hint, the real loader reads it, SAPIEN builds it (physics
only), every location stands in its room, every object rests on a placement, the movements
planner reaches every location, the seed decides where objects go and nothing else, and a
broken hint is one line at its file and line. The two competition arenas of ../shared are
checked by hand (docs/arenas.md), not here: the suite runs without ../shared."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from virbot_vr.body.robot import place_nodes
from virbot_vr.cli import main
from virbot_vr.core.arena import read_arena
from virbot_vr.core.vocabulary import load_vocabulary
from virbot_vr.house.layout import LAYOUT
from virbot_vr.house.loader import load_scene
from virbot_vr.house.scene import Scene
from virbot_vr.house.sim import Sim, render_unavailable
from virbot_vr.mind.planner import MovementsPlanner

TLALPAN = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "gpsr" / "arenas" / "Tlalpan2026"
HINT = (TLALPAN / LAYOUT).read_text()


def _import(out: Path, *more: str) -> int:
    return main(["import-arena", str(TLALPAN), "--out", str(out), *more])


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("arena") / "tlalpan"
    assert _import(out) == 0
    return out


@pytest.fixture(scope="module")
def scene(folder: Path) -> Scene:
    return load_scene(folder)


def test_the_import_says_what_it_wrote(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _import(tmp_path / "a") == 0
    out = capsys.readouterr().out
    first, *people = out.splitlines()  # then a line per person placed: who, where, pose, gesture, clothing
    assert "vocabulary.toml, scene.toml: 5 rooms, 15 locations" in first and 3 <= len(people) <= 5
    assert all(line.startswith("  ") and line.count(",") == 3 for line in people)
    assert "seed 0" in out and sorted(p.name for p in (tmp_path / "a").iterdir()) == ["scene.toml", "vocabulary.toml"]


def test_without_a_layout_hint_only_the_vocabulary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    arena = tmp_path / "arena"
    shutil.copytree(TLALPAN, arena)
    (arena / LAYOUT).unlink()
    assert main(["import-arena", str(arena), "--out", str(tmp_path / "out")]) == 0
    assert "no scene.toml (no layout hint" in capsys.readouterr().out
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["vocabulary.toml"]


def test_the_scene_builds_in_sapien_and_objects_stay_put(scene: Scene) -> None:
    sim = Sim(scene, visual=False)
    for body in sim.bodies.values():  # the reset puts them to sleep: let gravity have them
        body.wake_up()
    for _ in range(90):  # a second of physics
        sim.idle(1 / 90)
    for name, obj in scene.objects.items():
        pose = sim.object_pose(name)
        assert scene.support_at(pose.p) == obj.support, name
        assert np.linalg.norm(np.subtract(pose.p, obj.pose.p)) < 0.05, name


def test_every_location_stands_in_its_room(folder: Path, scene: Scene) -> None:
    arena = read_arena(TLALPAN)
    for w in arena.locations:
        room = scene.furniture[w.name].room if w.name in scene.furniture else scene.places[w.name].room
        assert w.name in scene.furniture or scene.places[w.name].mark, w.name
        assert scene.room_at(*(scene.furniture[w.name].pose.p[:2] if w.name in scene.furniture
                               else scene.places[w.name].xy)) == room
    assert scene.places["front-door"].mark and "front-door" not in scene.furniture
    table = scene.furniture["dining-table"]
    assert table.room == "dining-room" and table.kind.shape == "table"
    assert scene.furniture["bookcase"].kind.shelves and scene.furniture["armchair"].kind.shape == "chair"


def test_every_object_rests_on_a_placement_of_its_class_first(folder: Path, scene: Scene) -> None:
    vocabulary = load_vocabulary(folder / "vocabulary.toml")
    arena = read_arena(TLALPAN)
    assert {o.name for o in arena.objects} == set(scene.objects)
    for o in arena.objects:
        support = scene.objects[o.name].support
        assert vocabulary.in_category(support, "placement"), (o.name, support)
        keeps = [w.name for w in arena.locations if f"stores-{o.categories[0]}" in w.categories]
        assert support in keeps or not keeps, (o.name, support, keeps)


def test_the_movements_planner_reaches_every_location(scene: Scene) -> None:
    planner = MovementsPlanner(scene.graph)
    nodes = place_nodes(scene)
    start = scene.start["robot"].at
    arena = read_arena(TLALPAN)
    for room in (start, *(r.name for r in scene.rooms)):
        for w in arena.locations:
            path = planner.best_global_path(room, nodes[w.name])
            assert path is not None and path[0] == room and path[-1] == nodes[w.name], (room, w.name)
    path = planner.best_global_path(start, nodes["bathtub"])
    assert path == ("dining-room", "door-dining-room-bathroom", "bathroom", "bathtub")


def _without_people(text: str) -> list[str]:
    """The scene's lines but the [people] and [start] sections (tests/house/test_arena_people.py)."""
    out, skipping = [], False
    for line in text.splitlines():
        if line.startswith("["):
            skipping = line in ("[people]", "[start]")
        if not skipping:
            out.append(line)
    return out


def test_the_seed_places_objects_and_people_and_nothing_else(folder: Path, tmp_path: Path) -> None:
    assert _import(tmp_path / "again", "--seed", "0") == 0
    assert _import(tmp_path / "other", "--seed", "7") == 0
    first = (folder / "scene.toml").read_bytes()
    assert (tmp_path / "again" / "scene.toml").read_bytes() == first
    other = (tmp_path / "other" / "scene.toml").read_text()
    changed = [(a, b) for a, b in zip(_without_people(first.decode()), _without_people(other)) if a != b]
    assert len(changed) > 20 and all(b.split(" = ")[0] in load_scene(tmp_path / "other").objects or "seed" in b
                                     for _, b in changed)


def _line(text: str) -> int:
    return HINT[:HINT.index(text)].count("\n") + 1


@pytest.mark.parametrize(("old", "new", "at", "what"), [
    ("study = [7.0, 4.5, 10.0, 8.0]\n", "", "[rooms]", "maps/room_names.md:5) is missing from [rooms]"),
    ('"writing desk" = {', '"writting desk" = {', '"writing desk" = {', "did you mean 'writing desk'?"),
    ('height = 0.75, kind = "table", facing = "west"', 'height = 0.75, kind = "desk", facing = "west"',
     '"writing desk"', "unknown kind 'desk' (kinds: table, counter"),
    ("patio = [0.0, 4.5, 5.0, 8.0]", "patio = [0.0, 4.0, 5.0, 8.0]", "patio =", "overlaps the garage"),
    ("bathroom = [5.0, 4.5, 7.0, 8.0]", "bathroom = [5.0, 4.5, 6.8, 8.0]", "[rooms]", "in no room"),
    ("at = [8.0, 4.5]", "at = [8.0, 4.0]", "[[doors]]\nbetween = [\"dining room\", \"study\"]",
     "is not on a wall the dining room and study share (y = 4.5 from x = 7 to 10)"),
    ('"armchair" = { room = "study"', '"armchair" = { room = "bathroom"', '"armchair"', "is not inside the bathroom"),
])
def test_a_broken_hint_is_one_line_at_its_file_and_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                        old: str, new: str, at: str, what: str) -> None:
    assert old in HINT
    line = _line(at)
    arena = tmp_path / "arena"
    shutil.copytree(TLALPAN, arena)
    (arena / LAYOUT).write_text(HINT.replace(old, new, 1))
    assert main(["import-arena", str(arena), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert re.search(rf"maps/layout\.toml:{line}: ", err) and what in err, err
    assert not (tmp_path / "out").exists()  # checked before anything is written


def test_a_snapshot_of_the_arena(folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    if render_unavailable():  # no Vulkan here: one line, not a crash
        assert main(["snapshot", "--scene", str(folder), "--out", str(tmp_path / "x.png")]) == 2
        assert "cannot render" in capsys.readouterr().err
        return
    from PIL import Image

    from virbot_vr.app.house import House

    out = House(str(folder), visual=True, shader="trivial").snapshot(tmp_path / "x.png", size=(160, 120))
    img = np.asarray(Image.open(out).convert("RGB"))  # the first fixed camera, over the house; nobody in it
    assert img.shape == (120, 160, 3) and img.std() > 20


@pytest.mark.parametrize(("args", "what"), [
    (["--scene", "SCENE", "--trajectory", "put-that-there"], "--scene or --trajectory, not both"),
    (["--scene", "NOWHERE"], "no vocabulary.toml in"),
])
def test_snapshot_scene_mistakes(folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                 args: list[str], what: str) -> None:
    args = [a.replace("SCENE", str(folder)).replace("NOWHERE", str(tmp_path / "nowhere")) for a in args]
    assert main(["snapshot", *args, "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and what in err, err
