"""Plausibility checks: a story step the user could not do, a pose outside the house, a house
too large to map, TOML nested too deep, a header rate the records belie and a lexicon frame
with a role nobody fills are file:line errors; every CD reads back with the project's reader."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from virbot_vr.app.house import House
from virbot_vr.cli import main
from virbot_vr.core.cd import CD, parse
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.files import MAX_TOML_DEPTH, load_toml, scene_dir
from virbot_vr.house.loader import MAX_HOUSE_M, load_scene
from virbot_vr.house.trajectory import CSV_COLUMNS, load_trajectory, resolve

STORY = '''user = "mother"
start = "kitchen"

[[step]]
do = "walk"
to = "{to}"
{more}
[[step]]
do = "grab"
object = "{obj}"
'''


def _simulate(tmp_path: Path, capsys: pytest.CaptureFixture, to: str, obj: str, more: str = "") -> str:
    story = tmp_path / "s.toml"
    story.write_text(STORY.format(to=to, obj=obj, more=more))
    assert main(["simulate", str(story), "--out", str(tmp_path / "s.jsonl")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and not (tmp_path / "s.jsonl").exists()
    return err.strip().removeprefix(f"virbot: {story}:")


def test_milk_from_a_closed_fridge(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert _simulate(tmp_path, capsys, "fridge", "milk") == (
        "8: grab: the milk is in the fridge, whose door is shut (open it first)")


def test_a_newspaper_in_another_room(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert _simulate(tmp_path, capsys, "kitchen-table", "newspaper") == (
        "8: grab: the newspaper is in the living-room, the user in the kitchen (walk there first)")


def test_out_of_reach_across_the_room(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    err = _simulate(tmp_path, capsys, "kitchen-table", "bread")
    assert err.startswith("8: grab: the bread is ") and "out of reach (at most 1.3 m" in err


def test_the_fridge_opened_first_lets_the_milk_out(tmp_path: Path) -> None:
    from virbot_vr.house.usersim import load_story, simulate

    story = tmp_path / "s.toml"
    story.write_text(STORY.format(to="fridge", obj="milk", more='[[step]]\ndo = "open"\ndoor = "fridge"\n'))
    assert simulate(load_story(story)).duration > 1.0


def _poses(tr_name: str = "put-that-there", n: int = 40) -> tuple[str, list[dict]]:
    lines = resolve(tr_name).read_text().splitlines()
    return lines[0], [json.loads(x) for x in lines[1:] if '"speech"' not in x][:n]


def test_a_pose_outside_the_house_is_refused(tmp_path: Path) -> None:
    header, poses = _poses()
    poses[5]["head"][0] = 60.0  # 50 m east of a 10 m house
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join([header, *map(json.dumps, poses)]) + "\n")
    with pytest.raises(VirbotError) as err:
        load_trajectory(path)
    assert err.value.line == 7 and "head at [60, " in err.value.message and "outside the house" in err.value.message


def test_import_csv_refuses_a_user_outside_the_house(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    _, poses = _poses()
    rows = [",".join(CSV_COLUMNS)]
    for i, r in enumerate(poses):
        head = [r["head"][0] + (50.0 if i == 3 else 0.0), *r["head"][1:]]
        rows.append(",".join(str(v) for v in [r["t"], *head, *r["left"], *r["right"], 0, 0]))
    path = tmp_path / "vr.csv"
    path.write_text("\n".join(rows) + "\n")
    assert main(["import-csv", str(path), "--user", "mother", "--out", str(tmp_path / "o.jsonl")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"virbot: {path}:5: head at [") and "outside the house" in err


def test_a_header_rate_the_records_belie(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    header, poses = _poses()
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join([header.replace('"rate_hz":90', '"rate_hz":1000'), *map(json.dumps, poses)]) + "\n")
    assert main(["replay", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"virbot: {path}:1: rate_hz is 1000, but the poses of lines 2-22 come 90")
    assert err.count("\n") == 1
    short = tmp_path / "short.jsonl"  # too few poses to say: not checked
    short.write_text("\n".join([header.replace('"rate_hz":90', '"rate_hz":1000'), *map(json.dumps, poses[:4])]) + "\n")
    assert len(load_trajectory(short).records) == 4
    csv = tmp_path / "vr.csv"
    csv.write_text("\n".join([",".join(CSV_COLUMNS)] + [",".join(str(v) for v in [
        r["t"], *r["head"], *r["left"], *r["right"], 0, 0]) for r in poses]) + "\n")
    assert main(["import-csv", str(csv), "--user", "mother", "--rate", "30", "--out", str(tmp_path / "o.jsonl")]) == 2
    assert "rate_hz is 30, but the poses of lines 2-22 come 90" in capsys.readouterr().err


def _scene_copy(tmp_path: Path, old: str, new: str) -> Path:
    for name in ("scene.toml", "vocabulary.toml"):
        shutil.copy(scene_dir() / name, tmp_path / name)
    text = (tmp_path / "scene.toml").read_text()
    assert old in text
    (tmp_path / "scene.toml").write_text(text.replace(old, new))
    return tmp_path / "scene.toml"


@pytest.mark.parametrize("size", ["[1e300, 1e300]", "[5000, 5000]", f"[{MAX_HOUSE_M + 1:g}, 8.0]"])
def test_a_house_too_large_to_map(tmp_path: Path, size: str) -> None:
    path = _scene_copy(tmp_path, "size = [10.0, 8.0]", f"size = {size}")
    with pytest.raises(VirbotError) as err:
        load_scene(path)
    line = path.read_text().splitlines().index(f"size = {size}") + 1  # [house]'s size, wherever it is
    assert err.value.line == line and f"at most {MAX_HOUSE_M:g} m a side" in err.value.message


def test_a_room_outside_the_house(tmp_path: Path) -> None:
    path = _scene_copy(tmp_path, "size = [10.0, 8.0]", "size = [9.0, 8.0]")
    with pytest.raises(VirbotError, match=r"scene.toml:\d+: bathroom: rect .* reaches outside the house"):
        load_scene(path)


@pytest.mark.parametrize("nested", ["a = " + "[" * 600 + "]" * 600, "a = " + "{b = " * 600 + "1" + "}" * 600,
                                    'x = 1\ny = """[[[\n"""\nz = [\n' + "[" * (MAX_TOML_DEPTH + 1)])
def test_toml_nested_too_deep_is_one_line(tmp_path: Path, nested: str) -> None:
    path = tmp_path / "deep.toml"
    path.write_text(nested + "\n")
    with pytest.raises(VirbotError) as err:
        load_toml(path)
    assert err.value.line == nested.count("\n") + 1 and f"more than {MAX_TOML_DEPTH} deep" in err.value.message


def test_toml_headers_and_strings_are_no_nesting(tmp_path: Path) -> None:
    path = tmp_path / "ok.toml"
    path.write_text('[[step]]\ns = "' + "[" * 100 + '"\nt = \'{{{{\' # ' + "[" * 100 + "\n[a.b]\nx = [[1], [2]]\n")
    data, _ = load_toml(path)
    assert data["a"]["b"]["x"] == [[1], [2]]


def test_a_lexicon_role_nobody_fills(tmp_path: Path) -> None:
    from virbot_vr.core.vocabulary import load_vocabulary
    from virbot_vr.language.lexicon import load_lexicon

    text = (scene_dir().parent / "lexicon.toml").read_text()
    old = "(SPEAK (ACTOR ?actor) (OBJECT ?message) (TO ?person))"
    assert old in text
    bad = tmp_path / "lexicon.toml"
    bad.write_text(text.replace(old, old.replace("?message", "?mesage")))
    line = next(i for i, x in enumerate(bad.read_text().splitlines(), 1) if "?mesage" in x)
    with pytest.raises(VirbotError) as err:
        load_lexicon(load_vocabulary(), bad)
    assert err.value.line == line and "verb tell: unknown role '?mesage'" in err.value.message


def test_an_empty_filler_is_nil_so_every_cd_reads_back() -> None:
    cd = CD.of("LOC", object="milk", at="")
    assert str(cd) == "(LOC (OBJECT milk) (AT NIL))" and parse(str(cd)) == cd


def test_every_cd_of_a_session_reads_back(house: House) -> None:
    session = house.replay(resolve("put-that-there"))
    cds = [e.cd for e in session.events if e.cd is not None]
    assert cds and all(parse(str(cd)) == cd for cd in cds)
