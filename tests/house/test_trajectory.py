"""Trajectory files: the format round-trips, and every kind of bad record is named by
file:line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from virbot_vr.core.errors import VirbotError
from virbot_vr.house.trajectory import (
    CSV_COLUMNS,
    PoseRecord,
    SpeechRecord,
    dumps,
    import_csv,
    load_trajectory,
    resolve,
    save_trajectory,
)

HEADER = {"format": "virbot-trajectory", "version": 1, "scene": "kitchen", "user": "mother", "rate_hz": 90}
POSE = {"t": 0.0, "head": [1, 5, 1.6, 1, 0, 0, 0], "left": [1, 5.2, 0.8, 1, 0, 0, 0],
        "right": [1, 4.8, 0.8, 1, 0, 0, 0], "grip": {"left": 0.0, "right": 0.9}}


def _write(tmp_path: Path, lines: list[object]) -> Path:
    path = tmp_path / "t.jsonl"
    path.write_text("".join((x if isinstance(x, str) else json.dumps(x)) + "\n" for x in lines))
    return path


def _pose(t: float, **changes: object) -> dict:
    return {**POSE, "t": t, **changes}


def test_bundled_trajectories_read_back() -> None:
    for name in ("breakfast-mother", "newspaper-father", "put-that-there"):
        path = resolve(name)
        assert path.stat().st_size < 2_000_000
        tr = load_trajectory(name)
        assert tr.header.scene == "kitchen" and tr.header.rate_hz == 90
        assert tr.header.user == {"breakfast-mother": "mother", "newspaper-father": "father",
                                  "put-that-there": "mother"}[name]
        speech = [r for r in tr.records if isinstance(r, SpeechRecord)]
        assert speech and all(r.nbest for r in speech)


def test_breakfast_carries_the_milk_mail_confusion() -> None:
    tr = load_trajectory("breakfast-mother")
    nbests = [r.nbest for r in tr.records if isinstance(r, SpeechRecord)]
    assert (("robot bring the mail", 0.61), ("robot bring the milk", 0.58), ("robot bring the ink", 0.40)) in nbests


def test_round_trip_is_byte_identical(tmp_path: Path) -> None:
    src = resolve("put-that-there")
    tr = load_trajectory(src)
    out = tmp_path / "copy.jsonl"
    save_trajectory(tr, out)
    assert out.read_bytes() == src.read_bytes()


def test_good_records_parse(tmp_path: Path) -> None:
    path = _write(tmp_path, [HEADER, _pose(0.0), {"t": 0.0, "speech": {"nbest": [["robot come", 0.9]]}}, _pose(0.011)])
    tr = load_trajectory(path)
    assert isinstance(tr.records[0], PoseRecord) and tr.records[0].grips["right"] == 0.9
    assert isinstance(tr.records[1], SpeechRecord) and tr.records[1].nbest == (("robot come", 0.9),)
    assert tr.duration == pytest.approx(0.011)


def test_a_speech_record_may_say_when_the_words_ended(tmp_path: Path) -> None:
    said = {"t": 0.005, "end": 1.6, "speech": {"nbest": [["put that there", 0.9]]}}
    path = _write(tmp_path, [HEADER, _pose(0.0), said, _pose(0.011)])
    record = load_trajectory(path).records[1]
    assert isinstance(record, SpeechRecord) and record.end == 1.6
    assert json.loads(dumps(record)) == said


@pytest.mark.parametrize("bad, line, message", [
    ("{not json", 3, "not JSON"),
    (_pose(0.0), 3, "time must increase"),
    (_pose(-1.0), 3, "seconds from the start, 0 or more"),
    (_pose(0.02, head=[1, 5, 1.6, 0.9, 0, 0, 0]), 3, "not a unit quaternion"),
    (_pose(0.02, head=[1, 5, 1.6, 1, 0, 0]), 3, "must be [x, y, z, qw, qx, qy, qz]"),
    ('{"t": 0.02, "head": [1, NaN, 1.6, 1, 0, 0, 0], "left": [1, 5.2, 0.8, 1, 0, 0, 0], '
     '"right": [1, 4.8, 0.8, 1, 0, 0, 0]}', 3, "not a finite number"),
    (_pose(0.02, grip={"right": 1.5}), 3, "grip right must be a number from 0"),
    (_pose(0.02, wave=True), 3, "unknown field 'wave'"),
    ({"t": 0.02, "speech": {"nbest": [["robot", "high"]]}}, 3, "[text, score]"),
    ([1, 2], 3, "must be a JSON object"),
    ('{"t": 0.02, "head": [1%s, 5, 1.6, 1, 0, 0, 0]}' % ("0" * 400), 3, "not a finite number"),  # overflows a float
    (_pose(0.02, right=[1e300, 4.8, 0.8, 1, 0, 0, 0]), 3, "more than 10000 m from the scene's origin"),
    ("[" * 100_000 + "]" * 100_000, 3, "nested too deep"),
    ({"t": 10 ** 400}, 3, "t must be a finite number"),
    ('{"t": %s}' % ("9" * 5000), 3, "a number of more than 4300 digits"),  # past Python's int-parsing limit
    ({"t": 0.02, "speech": {"nbest": [["robot bring the milk " * 100, 0.5]]}}, 3, "at most 1000"),
    ({"t": 0.02, "speech": {"nbest": 5}}, 3, "[text, score]"),
    ({"t": 0.02, "speech": {"nbest": [["robot", 10 ** 400]]}}, 3, "[text, score]"),
    ({"t": 0.02, "end": 0.01, "speech": {"nbest": [["robot come", 1]]}}, 3, "end must be a finite number"),
    ({"t": 0.02, "end": "soon", "speech": {"nbest": [["robot come", 1]]}}, 3, "end must be a finite number"),
    ({"t": 0.02, "end": 600, "speech": {"nbest": [["robot come", 1]]}}, 3, "60 s after it"),
    ({"t": 0.02, "at": 1, "speech": {"nbest": [["robot come", 1]]}}, 3, "only t, end and speech"),
])
def test_bad_records_are_named_by_file_and_line(tmp_path: Path, bad: object, line: int, message: str) -> None:
    path = _write(tmp_path, [HEADER, _pose(0.0), bad, _pose(1.0)])
    with pytest.raises(VirbotError) as err:
        load_trajectory(path)
    assert err.value.line == line
    assert err.value.source and err.value.source.endswith("t.jsonl")
    assert message in err.value.message


def test_time_that_runs_backwards_is_named(tmp_path: Path) -> None:
    path = _write(tmp_path, [HEADER, _pose(0.5), {"t": 0.2, "speech": {"nbest": [["robot come", 1]]}}])
    with pytest.raises(VirbotError, match=r"t.jsonl:3: time runs backwards: t = 0.2 after t = 0.5"):
        load_trajectory(path)


@pytest.mark.parametrize("header, message", [
    ({**HEADER, "scene": "castle"}, "unknown scene 'castle'"),
    ({**HEADER, "user": "butler"}, "unknown user 'butler'"),
    ({**HEADER, "format": "bvh"}, "not a trajectory"),
    ({**HEADER, "version": 2}, "unsupported trajectory version"),
    ({**HEADER, "rate_hz": 0}, "rate_hz must be a positive number"),
    ({**HEADER, "rate_hz": 10 ** 400}, "rate_hz must be a positive number"),
    ({**HEADER, "scene": ""}, "the header must name the scene"),
    ({**HEADER, "scene": "../scenes/kitchen"}, "the header must name the scene"),
])
def test_bad_headers(tmp_path: Path, header: dict, message: str) -> None:
    with pytest.raises(VirbotError) as err:
        load_trajectory(_write(tmp_path, [header, _pose(0.0)]))
    assert err.value.line == 1 and message in err.value.message


def test_reading_is_lazy_so_earlier_records_survive(tmp_path: Path) -> None:
    from virbot_vr.house.trajectory import open_trajectory

    path = _write(tmp_path, [HEADER, _pose(0.0), _pose(0.01), "{oops"])
    seen = []
    with pytest.raises(VirbotError) as err, open_trajectory(path) as reader:
        for rec in reader:
            seen.append(rec.t)
    assert seen == [0.0, 0.01] and err.value.line == 4


def test_a_symlink_loop_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "a.jsonl").symlink_to(tmp_path / "b.jsonl")
    (tmp_path / "b.jsonl").symlink_to(tmp_path / "a.jsonl")
    with pytest.raises(VirbotError, match="a.jsonl: Too many levels of symbolic links"):
        load_trajectory(tmp_path / "a.jsonl")


def test_a_byte_that_is_not_utf8_is_named_by_line(tmp_path: Path) -> None:
    path = _write(tmp_path, [HEADER, _pose(0.0), _pose(0.01)])
    path.write_bytes(path.read_bytes() + b'{"t": 9\xe9}\n')
    with pytest.raises(VirbotError) as err:
        load_trajectory(path)
    assert err.value.line == 4 and "not UTF-8" in err.value.message


def test_audio_that_cannot_be_heard_names_the_trajectory_line(tmp_path: Path) -> None:
    from virbot_vr.app.house import House

    path = _write(tmp_path, [HEADER, _pose(0.0), {"t": 0.005, "speech": {"audio": "nowhere.wav"}}, _pose(0.01)])
    with pytest.raises(VirbotError) as err:
        House().perceive(path)
    assert err.value.line == 3 and "nowhere.wav: no such audio file" in err.value.message


def test_csv_with_a_column_twice(tmp_path: Path) -> None:
    path = tmp_path / "vr.csv"
    path.write_text(",".join([*CSV_COLUMNS, "head_x"]) + "\n")
    with pytest.raises(VirbotError, match=r"vr\.csv:1: column 'head_x' appears twice"):
        import_csv(path, "mother")


@pytest.mark.parametrize("data, line, message", [
    (b"\n0.2\xe9,1\n", 3, "not UTF-8"),
    (b'\n"' + b"x" * 200_000 + b'"\n', 3, "not CSV: field larger than field limit"),
])
def test_csv_that_is_not_text_or_not_csv(tmp_path: Path, data: bytes, line: int, message: str) -> None:
    path = tmp_path / "vr.csv"
    row = ",".join(["0.0", *["1,1,1.6,1,0,0,0"] * 3, "0", "0"])
    path.write_bytes((",".join(CSV_COLUMNS) + "\n" + row).encode() + data)
    with pytest.raises(VirbotError) as err:
        import_csv(path, "mother")
    assert err.value.line == line and message in err.value.message


def test_csv_import(tmp_path: Path) -> None:
    tr = load_trajectory("put-that-there")
    path = tmp_path / "vr.csv"
    rows = [",".join(CSV_COLUMNS)]
    for r in tr.poses[:50]:
        values = [r.t, *r.head.to_list(), *r.hands["left"].to_list(), *r.hands["right"].to_list(),
                  r.grips["left"], r.grips["right"]]
        rows.append(",".join(str(v) for v in values))
    path.write_text("\n".join(rows) + "\n")
    imported = import_csv(path, "mother")
    assert imported.header.rate_hz == pytest.approx(90, rel=0.01)
    assert [dumps(r) for r in imported.records] == [dumps(r) for r in tr.poses[:50]]
    from virbot_vr.cli import main
    assert main(["import-csv", str(path), "--user", "mother", "--out", str(tmp_path / "vr.jsonl")]) == 0
    assert load_trajectory(tmp_path / "vr.jsonl").poses[10] == imported.poses[10]
    rows[10] = rows[10].replace(",", ",x", 1)
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(VirbotError) as err:
        import_csv(path, "mother")
    assert err.value.line == 11
