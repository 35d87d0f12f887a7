"""MCAP out (issue 15 part 3): a replay written for Foxglove, read back with the mcap reader
and the Foxglove protobuf classes. The file holds what `virbot replay` prints, in the same
order, on simulation time; the same trajectory gives the same bytes."""

from __future__ import annotations

from pathlib import Path

import pytest
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.reader import make_reader

from virbot_vr.app.dialogue import run_dialogue
from virbot_vr.app.house import House
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.events import Event
from virbot_vr.house.sim import render_unavailable
from virbot_vr.house.trajectory import load_trajectory
from virbot_vr.viewer.mcap_log import McapLog, McapSummary, write_mcap

TRAJECTORY = "newspaper-father"
"""7.7 s of the father, then the robot brings the newspaper and says so (39 s in all)."""
SCHEMAS = {"/tf": "foxglove.FrameTransforms", "/scene": "foxglove.SceneUpdate", "/events": "foxglove.Log",
           "/replies": "foxglove.Log"}
CLASSES = {"foxglove.FrameTransforms": FrameTransforms, "foxglove.SceneUpdate": SceneUpdate,
           "foxglove.Log": Log, "foxglove.CompressedImage": CompressedImage}


def _read(path: Path) -> tuple[dict[str, str], dict[str, list[tuple[int, object]]], dict[int, int]]:
    """(topic -> schema name, topic -> [(log time, decoded message)] in file order, the
    summary's counts by channel id)."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert all(c.message_encoding == "protobuf" for c in summary.channels.values())
        assert all(s.encoding == "protobuf" for s in summary.schemas.values())
        messages: dict[str, list[tuple[int, object]]] = {topic: [] for topic in schemas}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert schema is not None
            messages[channel.topic].append((message.log_time, CLASSES[schema.name].FromString(message.data)))
        return schemas, messages, dict(summary.statistics.channel_message_counts)


@pytest.fixture(scope="module")
def written(house: House, tmp_path_factory: pytest.TempPathFactory) -> tuple[McapSummary, list[Event], list[Event],
                                                                             bytes]:
    """(the summary, the events `virbot replay` gives, those write_mcap passed on, the
    second write's bytes)."""
    out = tmp_path_factory.mktemp("mcap")
    plain: list[Event] = []
    house.replay(TRAJECTORY, on_event=plain.append, keep_events=False)
    passed: list[Event] = []
    summary = write_mcap(TRAJECTORY, out / "a.mcap", house=house, on_event=passed.append)
    write_mcap(TRAJECTORY, out / "b.mcap", house=house)
    return summary, plain, passed, (out / "b.mcap").read_bytes()


def test_the_replay_is_the_one_virbot_replay_gives(written) -> None:
    _, plain, passed, _ = written
    assert [e.line() for e in passed] == [e.line() for e in plain]
    assert any(e.source == "say" for e in plain)  # /replies has something to hold


def test_every_channel_with_its_schema_and_counts(written) -> None:
    summary, plain, _, _ = written
    schemas, messages, counts = _read(summary.path)
    assert schemas == SCHEMAS
    assert {topic: len(m) for topic, m in messages.items()} == dict(summary.messages)
    assert sorted(counts.values()) == sorted(summary.messages.values())
    assert summary.messages["/events"] == len(plain)
    assert summary.messages["/replies"] == sum(e.source in ("say", "answer") for e in plain)
    # the user at every pose record, the robot at every frame (the user's and the robot's idle steps after)
    poses = load_trajectory(TRAJECTORY).poses
    assert summary.user_frames == len(poses)
    assert summary.messages["/tf"] == summary.frames > len(poses)
    tfs = [m for _, m in messages["/tf"]]
    assert sum(any(t.child_frame_id == "user/head" for t in m.transforms) for m in tfs) == len(poses)
    assert all({t.parent_frame_id for t in m.transforms} == {"world"} for m in tfs)
    assert all(m.transforms[-1].child_frame_id == "robot/base" for m in tfs)
    first = tfs[0].transforms
    assert [t.child_frame_id for t in first] == ["user/head", "user/left_hand", "user/right_hand", "robot/base"]
    assert (first[0].translation.x, first[0].rotation.w) == pytest.approx((poses[0].head.p[0], poses[0].head.q[0]))
    assert summary.end == pytest.approx(plain[-1].t, abs=0.02)


def test_times_never_go_back_and_are_simulation_time(written) -> None:
    summary, plain, _, _ = written
    _, messages, _ = _read(summary.path)
    for topic, m in messages.items():
        times = [t for t, _ in m]
        assert times == sorted(times), topic
    assert messages["/tf"][0][0] == 0 and messages["/scene"][0][0] == 0
    assert messages["/tf"][-1][0] == round(summary.end * 1e9)


def test_each_log_is_an_event_line(written) -> None:
    summary, plain, _, _ = written
    _, messages, _ = _read(summary.path)
    logs = messages["/events"]
    assert [m.message for _, m in logs] == [e.line() for e in plain]
    assert [m.name for _, m in logs] == [str(e.source) for e in plain]
    assert {m.level for _, m in logs} == {Log.INFO}
    assert [t for t, _ in logs] == [round(e.t * 1e9) for e in plain]
    assert [m.timestamp.ToNanoseconds() for _, m in logs] == [t for t, _ in logs]
    said = [e.text for e in plain if e.source == "say"]
    assert [m.message for _, m in messages["/replies"]] == said == ["Here is the newspaper."]


def test_the_house_once_then_what_moved(written, house: House) -> None:
    summary, _, _, _ = written
    _, messages, _ = _read(summary.path)
    (t0, start), *updates = messages["/scene"]
    ids = {e.id for e in start.entities}
    scene = house.scene
    assert {"house/floor", "house/walls", "robot", "user/head", "user/left_hand", "user/right_hand"} <= ids
    assert {f"objects/{n}" for n in scene.objects} <= ids
    assert {f"house/{f.room}/{n}" for n, f in scene.furniture.items()} <= ids
    robot = next(e for e in start.entities if e.id == "robot")
    assert robot.frame_id == "robot/base" and robot.frame_locked and (robot.cubes or robot.cylinders)
    assert updates and all(m.entities for _, m in updates)
    moved = [e for _, m in updates for e in m.entities if e.id == "objects/newspaper"]
    assert moved, "the newspaper the robot carries moves in /scene"
    a, b = moved[0], moved[-1]
    shape = (a.cubes or a.cylinders or a.spheres)[0].pose.position
    last = (b.cubes or b.cylinders or b.spheres)[0].pose.position
    assert abs(shape.x - last.x) + abs(shape.y - last.y) > 0.5


def test_two_writes_give_the_same_bytes(written) -> None:
    summary, _, _, again = written
    assert summary.path.read_bytes() == again


def test_a_session_of_turns_goes_out_too(house: House, tmp_path: Path) -> None:
    """The streaming writer on `virbot session`'s path: the Sim watched, the events fed."""
    lines: list[str] = []
    with McapLog(tmp_path / "s.mcap", house.scene) as log:
        def heard(e: Event) -> None:
            lines.append(e.line())
            log.on_event(e)

        run_dialogue(house, ["where is the bread?"], "mother", on_event=heard, sim=log.watch(house.sim))
    summary = log.close()
    _, messages, _ = _read(summary.path)
    assert [m.message for _, m in messages["/events"]] == lines
    assert summary.messages["/replies"] >= 1 and summary.frames > 0 and summary.user_frames > 0


@pytest.mark.parametrize("where", ["folder", "under-a-file"])
def test_a_path_that_cannot_be_written_is_one_line(house: House, tmp_path: Path, where: str) -> None:
    (tmp_path / "plain.txt").write_text("x")
    out = tmp_path if where == "folder" else tmp_path / "plain.txt" / "out.mcap"
    with pytest.raises(VirbotError) as caught:
        write_mcap(TRAJECTORY, out, house=house)
    message = str(caught.value)
    assert "\n" not in message and str(out) in message and "MCAP" in message


def test_a_picture_on_its_camera_channel(tmp_path: Path) -> None:
    """One tiny picture (rendering on the CPU is slow): the channel, its PNG, its time."""
    if render_unavailable():
        with pytest.raises(VirbotError, match="snapshots"):
            write_mcap(TRAJECTORY, tmp_path / "p.mcap", house=House(), snapshots_every=60.0, size=(64, 48))
        return
    house = House(visual=True, shader="trivial")
    summary = write_mcap(TRAJECTORY, tmp_path / "p.mcap", house=house, snapshots_every=60.0, size=(64, 48))
    schemas, messages, _ = _read(summary.path)
    assert schemas["/camera/kitchen"] == "foxglove.CompressedImage"
    ((t, picture),) = messages["/camera/kitchen"]
    assert t == 0 and picture.format == "png" and picture.data[:8] == b"\x89PNG\r\n\x1a\n"
    assert picture.frame_id == "camera/kitchen"


def test_virbot_replay_and_session_write_mcap(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """`--mcap` on the command line: the file holds every event the command printed, and the
    user's and the robot's frames."""
    from virbot_vr.cli import main

    out = tmp_path / "replay.mcap"
    assert main(["replay", "put-that-there", "--mcap", str(out)]) == 0
    printed, err = capsys.readouterr()
    schemas, messages, _ = _read(out)
    assert schemas == SCHEMAS
    assert [m.message for _, m in messages["/events"]] == printed.splitlines()
    frames = {t.child_frame_id for _, m in messages["/tf"] for t in m.transforms}
    assert frames == {"user/head", "user/left_hand", "user/right_hand", "robot/base"}
    assert f"# {out}: " in err
    turns = tmp_path / "turns.txt"
    turns.write_text("say robot go to the kitchen\nwait\n")
    assert main(["session", str(turns), "--mcap", str(tmp_path / "session.mcap")]) == 0
    printed = capsys.readouterr().out
    _, messages, _ = _read(tmp_path / "session.mcap")
    assert [m.message for _, m in messages["/events"]] == printed.splitlines()
