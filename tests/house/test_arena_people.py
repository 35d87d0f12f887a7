"""People with attributes in an arena episode (issue 14, part 2): ``import-arena --seed N``
places a few of the arena's named people, each with a pose, a gesture and clothing in the
atoms of docs/gpsr.md; the loader checks them, the scene holds them as ground truth, and
SAPIEN draws them (physics only here: arm poses are read from the simulation, not pixels)."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from virbot_vr.cli import main
from virbot_vr.core.arena import read_arena
from virbot_vr.house.arena_scene import scene_text
from virbot_vr.house.layout import read_layout
from virbot_vr.house.loader import load_scene
from virbot_vr.house.people import ARM, COLOUR_RGB, GARMENT_SHAPE, atoms
from virbot_vr.house.scene import Scene
from virbot_vr.house.sim import Sim

ROOT = Path(__file__).resolve().parents[2]
TLALPAN = ROOT / "benchmarks" / "data" / "gpsr" / "arenas" / "Tlalpan2026"


def _import(out: Path, seed: int = 0) -> Path:
    assert main(["import-arena", str(TLALPAN), "--out", str(out), "--seed", str(seed)]) == 0
    return out


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _import(tmp_path_factory.mktemp("tlalpan"))


@pytest.fixture(scope="module")
def texts() -> dict[int, str]:
    """scene.toml of seeds 0..19 (laid out in memory: no files, no loading)."""
    arena = read_arena(TLALPAN)
    layout = read_layout(TLALPAN / "maps" / "layout.toml", arena)
    return {seed: scene_text(layout, arena, seed) for seed in range(20)}


def _people(text: str) -> dict[str, dict[str, object]]:
    data = tomllib.loads(text)
    return {n: {**data["people"][n], **data["start"][n]} for n in data["start"] if n not in ("robot", "user")}


def _with(folder: Path, out: Path, name: str, section: str, **fields: object) -> Path:
    """A copy of the scene with one person's [people] or [start] row changed (None: left out)."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "vocabulary.toml").write_bytes((folder / "vocabulary.toml").read_bytes())
    text = (folder / "scene.toml").read_text()
    head, rest = text.split(f"[{section}]\n", 1)
    row = tomllib.loads(text)[section][name]
    row.update(fields)
    row = {k: v for k, v in row.items() if v is not None}
    line = f"{name} = {{ " + ", ".join(f"{k} = {_toml(v)}" for k, v in row.items()) + " }"
    rest = re.sub(rf"^{re.escape(name)} = .*$", line, rest, count=1, flags=re.M)
    (out / "scene.toml").write_text(f"{head}[{section}]\n{rest}")
    return out


def _toml(v: object) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(v)


def test_seeded_people_are_the_same_for_a_seed_and_change_with_it(folder: Path, tmp_path: Path,
                                                                  texts: dict[int, str]) -> None:
    assert (_import(tmp_path / "again") / "scene.toml").read_bytes() == (folder / "scene.toml").read_bytes()
    names = {w.name for w in read_arena(TLALPAN).names}
    episodes = [_people(t) for t in texts.values()]
    assert all(3 <= len(p) <= 5 and set(p) <= names for p in episodes)
    assert len({repr(sorted(p.items())) for p in episodes}) == len(episodes)  # every seed its own episode
    poses = {row["pose"] for p in episodes for row in p.values()}
    gestures = {row.get("gesture", "") for p in episodes for row in p.values()}
    assert poses == {"standing", "sitting", "lying"} and gestures == {"", *atoms()["gesture"]}


def test_every_person_is_at_a_reachable_place_in_a_room(texts: dict[int, str], tmp_path: Path) -> None:
    scene = load_scene(_import(tmp_path / "five", 5))  # seed 5: lying on the hammock, sitting in the armchair
    facts = scene.people_facts
    assert {f.pose for f in facts.values()} == {"standing", "sitting", "lying"}
    robot = scene.start["robot"].at
    for name, f in facts.items():
        place = scene.places[f.at]
        assert f.room == place.room and place.stop and scene.path(robot, f.at)[-1] == f.at
        x, y, _ = scene.figure_pose(name).p
        room = next(r for r in scene.rooms if r.name == f.room)
        assert room.holds(x, y), (name, x, y, room)
    sitting = next(n for n, f in facts.items() if f.pose == "sitting")
    lying = next(n for n, f in facts.items() if f.pose == "lying")
    assert facts[sitting].at == "armchair" and facts[lying].at == "hammock"
    for text in texts.values():  # standing people never where the user waits, two never at one place
        start = tomllib.loads(text)["start"]
        people = [row["at"] for n, row in start.items() if n != "robot"]
        assert len(set(people)) == len(people)


def test_the_attributes_are_docs_gpsr_atoms_and_drawn_so(tmp_path: Path, texts: dict[int, str]) -> None:
    words = atoms()
    assert set(COLOUR_RGB) == set(words["colour"]) and set(GARMENT_SHAPE) == set(words["garment"])
    gpsr = (ROOT / "docs" / "gpsr.md").read_text()
    for kind in ("gesture", "pose", "colour", "garment"):  # the lexicon's lists are docs/gpsr.md's table
        row = next(line for line in gpsr.splitlines() if line.startswith(f"| {kind} |"))
        assert re.findall(r"`([a-z-]+)`", row) == list(words[kind]), kind
    for text in texts.values():
        for row in _people(text).values():
            assert row["pose"] in words["pose"] and row.get("gesture", "waving") in words["gesture"]
            assert row["colour"] in words["colour"] and row["garment"] in words["garment"]
    scene = load_scene(_import(tmp_path / "five", 5))
    for name, f in scene.people_facts.items():
        torso = scene.figure(name).body[-1]
        assert torso.colour == COLOUR_RGB[f.colour] and scene.people[name].colour == COLOUR_RGB[f.colour]
    assert "user" not in scene.people_facts


@pytest.mark.parametrize(("section", "field", "value", "message"), [
    ("start", "pose", "dancing", "unknown pose 'dancing' (poses: sitting, standing, lying)"),
    ("start", "gesture", "saluting", "unknown gesture 'saluting' (gestures: waving, raising-left-arm"),
    ("people", "colour", "teal", "unknown colour 'teal' (colours: blue, yellow"),
    ("people", "garment", "hat", "unknown garment 'hat' (garments: t-shirt, shirt"),
])
def test_a_bad_attribute_is_one_line_at_its_line(folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 section: str, field: str, value: str, message: str) -> None:
    name = next(iter(load_scene(folder).people_facts))
    bad = _with(folder, tmp_path / "bad", name, section, **{field: value})
    line = next(i for i, text in enumerate((bad / "scene.toml").read_text().splitlines(), 1)
                if text.startswith(f"{name} = ") and f'"{value}"' in text)
    assert main(["say", "--scene", str(bad), "go to the patio"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"scene.toml:{line}: {name}: {message}" in err, err


def test_a_gesture_moves_the_arm_in_sapien(folder: Path, tmp_path: Path) -> None:
    name = next(n for n, f in load_scene(folder).people_facts.items() if f.pose == "standing")
    hands = {}
    for gesture in ("", "raising-left-arm", "pointing-left", "waving"):
        out = _with(folder, tmp_path / (gesture or "none"), name, "start", pose="standing", gesture=gesture or None)
        scene = load_scene(out)
        assert scene.people_facts[name].gesture == gesture
        sim = Sim(scene, visual=False)
        body = scene.figure_pose(name)
        got = {}
        for side in ("left", "right"):
            pivot = sim.limb_pose(name, side)  # read back from SAPIEN
            assert np.allclose(pivot.p, scene.limb_pose(name, next(lb for lb in scene.figure(name).limbs
                                                                   if lb.side == side)).p, atol=1e-5)
            got[side] = body.inverse().transform(pivot.transform((0.0, 0.0, -ARM)))  # the hand, in the body frame
        hands[gesture] = got
        head = scene.figure(name).body[0].centre[2]
        if gesture == "raising-left-arm":
            assert got["left"][2] > head and got["right"][2] < 1.0
    rest = hands[""]
    assert rest["left"][2] < 1.0 and rest["right"][2] < 1.0  # both hang at rest
    assert hands["pointing-left"]["left"][1] > rest["left"][1] + 0.4  # out to the person's own left
    shoulder = next(lb for lb in scene.figure(name).limbs if lb.side == "left").shoulder.p[2]
    assert abs(hands["pointing-left"]["left"][2] - shoulder) < 0.05  # level with the shoulder
    assert hands["waving"]["right"][2] > 1.3 and hands["waving"]["left"][2] < 1.0


def test_pose_and_garment_change_the_body(folder: Path, tmp_path: Path) -> None:
    scene = load_scene(_import(tmp_path / "five", 5))
    facts = scene.people_facts
    by_pose = {f.pose: n for n, f in facts.items()}

    def head(name: str) -> np.ndarray:
        return scene.figure_pose(name).transform(scene.figure(name).body[0].centre)

    standing, sitting, lying = by_pose["standing"], by_pose["sitting"], by_pose["lying"]
    assert head(sitting)[2] < scene.people[sitting].eye_height - 0.2  # lower...
    assert abs(head(standing)[2] - scene.people[standing].eye_height) < 1e-6
    thighs = [p for p in scene.figure(sitting).body if p.size[0] > 0.4]
    assert len(thighs) == 2  # ... and bent: the thighs forward
    up = scene.figure_pose(lying).axis(2)
    assert abs(up[2]) < 1e-6 and head(lying)[2] < 1.0  # lying: the body's up is horizontal
    longer = {}  # the same person in a coat and in a t-shirt
    for garment in ("coat", "t-shirt"):
        s = load_scene(_with(tmp_path / "five", tmp_path / garment, standing, "people", garment=garment))
        longer[garment] = s.figure(standing).body[-1].size[2]
    assert longer["coat"] > longer["t-shirt"] + 0.3


def test_the_kitchen_people_are_as_they_were() -> None:
    kitchen: Scene = load_scene("kitchen")
    assert dict(kitchen.people_facts) == {}
    father = kitchen.figure("father")
    assert father.body == kitchen.figure_parts("father") and father.limbs == ()
    assert kitchen.figure_pose("father") == kitchen.start_pose("father")


def test_the_viewer_draws_the_people(folder: Path) -> None:
    import meshcat

    from virbot_vr.viewer.stage import Stage, _PageWindow, draw_house

    paths: list[str] = []

    class Window(_PageWindow):
        def send(self, command: object) -> None:
            paths.append(command.lower()["path"])  # type: ignore[attr-defined]
            super().send(command)

    scene = load_scene(folder)
    draw_house(Stage(meshcat.Visualizer(window=Window())), scene)
    for name in scene.people_facts:
        assert any(p.endswith(f"people/{name}/body") for p in paths)
        assert any(p.endswith(f"people/{name}/left-arm") for p in paths)
