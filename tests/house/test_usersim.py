"""The user simulator: storyboards are checked with file:line errors, walks follow the place
graph, heads turn to targets, and the same seed gives the same bytes."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from virbot_vr.cli import main
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import scene_dir
from virbot_vr.house.loader import load_scene
from virbot_vr.house.trajectory import PoseRecord, dumps
from virbot_vr.house.usersim import UserSim, load_story, simulate

STORY = '''user = "mother"
start = "kitchen"
seed = 3

[[step]]
do = "walk"
to = "living-room"

[[step]]
do = "{do}"
{arg}
'''


def _story(tmp_path: Path, do: str, arg: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(STORY.format(do=do, arg=arg))
    return path


@pytest.mark.parametrize("do, arg, message", [
    ("dance", "", "each step needs do = one of"),
    ("walk", 'to = "attic"', "unknown to 'attic'"),
    ("grab", 'thing = "milk"', "unknown argument 'thing'"),
    ("open", 'door = "sofa"', "unknown door 'sofa'"),
    ("pour", 'into = "glass"', "holds nothing"),
])
def test_story_mistakes_name_the_step_line(tmp_path: Path, do: str, arg: str, message: str) -> None:
    with pytest.raises(VirbotError) as err:
        simulate(load_story(_story(tmp_path, do, arg)))
    assert message in err.value.message
    assert err.value.source.endswith("s.toml") and err.value.line == 9


@pytest.mark.parametrize("header, message", [
    ("rate = 60", "unknown key 'rate' (a story has gaze_noise, jitter,"),  # not rate_hz: was dropped unsaid
    ('seated = "no"', "seated must be true or false"),  # was read as true
])
def test_story_header_mistakes_name_their_line(tmp_path: Path, header: str, message: str) -> None:
    path = tmp_path / "s.toml"
    path.write_text(f'user = "mother"\nstart = "kitchen"\n{header}\n\n[[step]]\ndo = "walk"\nto = "sofa"\n')
    with pytest.raises(VirbotError) as err:
        load_story(path)
    assert message in err.value.message and err.value.line == 3


def test_walk_follows_the_place_graph_through_the_doors() -> None:
    scene = load_scene()
    u = UserSim(scene, "mother", "bedroom", rate_hz=60)
    u.walk("fridge")
    heads = np.array([r.head.p for r in u.records if isinstance(r, PoseRecord)])
    for door in ("door-dining-bed", "door-kitchen-dining"):
        assert np.min(np.linalg.norm(heads[:, :2] - scene.places[door].xy, axis=1)) < 0.05
    steps = np.linalg.norm(np.diff(heads[:, :2], axis=0), axis=1) * 60
    assert steps.max() <= scene.people["mother"].speed * 1.01  # walking pace, no jumps
    assert np.linalg.norm(heads[-1, :2] - scene.places["fridge"].xy) < 1e-6


def test_the_head_turns_to_what_is_looked_at() -> None:
    scene = load_scene()
    u = UserSim(scene, "father", "sofa", seated=True, yaw=math.pi / 2)
    u.look("tv", 1.5)
    last = u.records[-1]
    gaze = last.head.axis(0)
    to_tv = scene.aim_point("tv") - np.array(last.head.p)
    assert math.degrees(math.acos(np.dot(gaze, to_tv) / np.linalg.norm(to_tv))) < 1.0
    assert last.head.p[2] == pytest.approx(scene.people["father"].eye_height - scene.avatar.seated_drop)


def test_same_seed_same_bytes_other_seed_other_noise() -> None:
    story = load_story("put-that-there")
    a = [dumps(r) for r in simulate(story).records]
    b = [dumps(r) for r in simulate(story).records]
    assert a == b
    other = [dumps(r) for r in simulate(dataclasses.replace(story, seed=story.seed + 1)).records]
    assert len(other) == len(a) and other != a


@pytest.mark.parametrize("change, message", [
    (('seed = 13', 'gaze_noise = "lots"'), "7: gaze_noise must be a number of at least 0 and at most 90"),
    (('seed = 13', 'pointing_noise = -3'), "7: pointing_noise must be a number of at least 0 and at most 90"),
    (('seed = 13', 'seed = 1.5'), "7: seed must be a whole number"),
    (('rate_hz = 90', 'rate_hz = 1e7'), "6: rate_hz must be a number of at least 1 and at most 1000"),
    (('for = 2.2', 'for = "long"'), "14: point: for must be a positive number up to 3600"),
    (('for = 2.2', 'for = 1e7'), "14: point: for must be a positive number up to 3600"),
    (('at = "coffee-table"', 'at = ["coffee-table"]'),
     "14: point: unknown target ['coffee-table'] (a name, or for point a list of 3 numbers)"),
    (('[[step]]\ndo = "point"\nat = "coffee-table"', '[[ step ]]\ndo = "point"\nat = "moon"'),
     "14: point: unknown target 'moon' (a name, or for point a list of 3 numbers)"),
    (('user = "mother"', 'user = ["mother"]'), "3: user must be one of mother, father, john, mary"),
    (('nbest = [["put the newspaper over there", 0.77], ["put the newspaper over here", 0.52]]',
      'nbest = ["put it there"]'), '14: point: nbest must be a list of ["words", score] pairs'),
    (('nbest = [["put the newspaper over there", 0.77], ["put the newspaper over here", 0.52]]',
      'nbest = [["", 0.5]]'), '14: point: nbest must be a list of ["words", score] pairs'),
])
def test_bad_story_values_name_their_line(tmp_path, capsys, change, message) -> None:
    text = (scene_dir("kitchen") / "stories" / "put-that-there.toml").read_text()
    assert change[0] in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(change[0], change[1]))
    assert main(["simulate", str(bad), "--out", str(tmp_path / "x.jsonl")]) == 2
    assert capsys.readouterr().err.strip() == f"virbot: {bad}:{message}"


def test_a_step_written_as_a_single_table_names_its_line(tmp_path, capsys) -> None:
    bad = tmp_path / "one.toml"
    bad.write_text('user = "mother"\nstart = "kitchen"\n\n[step]\ndo = "walk"\nto = "living-room"\n')
    assert main(["simulate", str(bad), "--out", str(tmp_path / "x.jsonl")]) == 2
    assert capsys.readouterr().err.strip() == f"virbot: {bad}:4: each step is a [[step]] table (two brackets)"


def test_an_integer_too_large_for_a_float_is_one_line(tmp_path, capsys) -> None:
    text = (scene_dir("kitchen") / "stories" / "put-that-there.toml").read_text()
    bad = tmp_path / "big.toml"
    bad.write_text(text.replace("seed = 13", "seed = 1" + "0" * 400))
    assert main(["simulate", str(bad), "--out", str(tmp_path / "x.jsonl")]) == 2
    assert capsys.readouterr().err.strip() == f"virbot: {bad}:7: seed must be a number of at least 0"
