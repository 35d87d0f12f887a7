"""ROS 2 bags in (virbot_vr/house/rosbag.py): a bundled trajectory written as a bag, with
rosbags itself, in both storages and both ways of giving poses (tf, PoseStamped topics),
comes back pose for pose and replays to the same CDs; a bad bag is one line naming it."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import pytest
from rosbags.interfaces import Connection
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from virbot_vr.app.house import House
from virbot_vr.cli import main
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.events import Event
from virbot_vr.house.rosbag import import_bag
from virbot_vr.house.trajectory import PoseRecord, SpeechRecord, Trajectory, load_trajectory

STORE = get_typestore(Stores.ROS2_HUMBLE)
T = STORE.types
EPOCH_NS = 1_766_000_000 * 10**9
"""Bags carry wall-clock stamps: the import starts the trajectory at 0."""
FRAMES = {"head": "vr_head", "left": "left_hand", "right": "right_hand"}
TOPICS = {"head": "/vr/head", "left": "/vr/left_hand", "right": "/vr/right_hand"}
GRIPS = {"left": "/vr/left_grip", "right": "/vr/right_grip"}
SPEECH = "/speech"
STORAGES = [StoragePlugin.SQLITE3, StoragePlugin.MCAP]
Change = Callable[[str, float, list[float]], list[float]]
"""What a test does to one part's pose list [x, y, z, qw, qx, qy, qz] at time t, to spoil it."""


@pytest.fixture(scope="module")
def original() -> Trajectory:
    return load_trajectory("put-that-there")


def _ns(t: float) -> int:
    return EPOCH_NS + round(t * 1e9)


def _header(ns: int, frame: str) -> Any:
    return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9),
                                    frame_id=frame)


def _ros(values: Sequence[float], kind: str) -> tuple[Any, Any]:
    """A trajectory's [x, y, z, qw, qx, qy, qz] as ROS's ``kind`` (Vector3, Point) and its
    (x, y, z, w) quaternion."""
    x, y, z, qw, qx, qy, qz = values
    return T[f"geometry_msgs/msg/{kind}"](x=x, y=y, z=z), T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)


def write_bag(path: Path, trajectory: Trajectory, storage: StoragePlugin = StoragePlugin.SQLITE3, *,
              tf: bool = True, world: str = "world", grips: bool = False, change: Change | None = None,
              parts_at: Callable[[int], Sequence[str]] = lambda i: ("head", "left", "right"),
              late_ns: int = 0) -> Path:
    """``trajectory`` as a ROS 2 bag: its poses on /tf (or PoseStamped topics), its speech's
    best hypotheses on /speech, its grips (``grips``) on Float32 topics; every message's bag
    time its stamp, ``late_ns`` later. ``parts_at(i)``: which parts the i-th pose record publishes."""
    with Writer(path, version=9, storage_plugin=storage) as w:
        def conn(topic: str, msgtype: str) -> Connection:
            return w.add_connection(topic, msgtype, typestore=STORE)

        if tf:
            tf_conn = conn("/tf", "tf2_msgs/msg/TFMessage")
        else:
            pose_conns = {p: conn(t, "geometry_msgs/msg/PoseStamped") for p, t in TOPICS.items()}
        speech = conn(SPEECH, "std_msgs/msg/String")
        grip_conns = {h: conn(t, "std_msgs/msg/Float32") for h, t in GRIPS.items()} if grips else {}
        for i, r in enumerate(trajectory.poses):
            ns = _ns(r.t)
            parts = {"head": r.head.to_list(), **{h: r.hands[h].to_list() for h in ("left", "right")}}
            chosen = {p: (change(p, r.t, v) if change else v) for p, v in parts.items() if p in parts_at(i)}
            if tf:
                transforms = []
                for p, v in chosen.items():
                    translation, rotation = _ros(v, "Vector3")
                    transforms.append(T["geometry_msgs/msg/TransformStamped"](
                        header=_header(ns, world), child_frame_id=FRAMES[p],
                        transform=T["geometry_msgs/msg/Transform"](translation=translation, rotation=rotation)))
                msg = T["tf2_msgs/msg/TFMessage"](transforms=transforms)
                w.write(tf_conn, ns + late_ns, STORE.serialize_cdr(msg, "tf2_msgs/msg/TFMessage"))
            else:
                for p, v in chosen.items():
                    position, orientation = _ros(v, "Point")
                    pose = T["geometry_msgs/msg/Pose"](position=position, orientation=orientation)
                    msg = T["geometry_msgs/msg/PoseStamped"](header=_header(ns, world), pose=pose)
                    w.write(pose_conns[p], ns + late_ns, STORE.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))
            for h, c in grip_conns.items():
                grip = T["std_msgs/msg/Float32"](data=r.grips[h])
                w.write(c, ns + late_ns, STORE.serialize_cdr(grip, "std_msgs/msg/Float32"))
        for s in trajectory.records:
            if isinstance(s, SpeechRecord):
                text = T["std_msgs/msg/String"](data=s.nbest[0][0])
                w.write(speech, _ns(s.t) + late_ns, STORE.serialize_cdr(text, "std_msgs/msg/String"))
    return path


def read_bag(path: Path, tf: bool = True, **kw: object) -> Trajectory:
    names = FRAMES if tf else TOPICS
    kw.setdefault("speech", SPEECH)
    return import_bag(path, "mother", names["head"], names["left"], names["right"], **kw)  # type: ignore[arg-type]


def _same_poses(got: Trajectory, want: Trajectory, t_shift: float = 0.0) -> None:
    assert len(got.poses) == len(want.poses)
    for a, b in zip(got.poses, want.poses, strict=True):
        assert a.t == pytest.approx(b.t - t_shift, abs=1e-6)
        assert a.to_json() == {**b.to_json(), "t": a.to_json()["t"]}


def _speech(trajectory: Trajectory) -> list[tuple[float, str]]:
    return [(round(r.t, 4), r.nbest[0][0]) for r in trajectory.records if isinstance(r, SpeechRecord)]


def _cds(house: House, trajectory: Trajectory) -> list[tuple[str, str]]:
    """Every CD a whole replay gives (perception, language, fusion, planner, world), in order."""
    events: list[Event] = []
    house.replay(trajectory, on_event=events.append)
    return [(str(e.source), str(e.cd)) for e in events if e.cd is not None]


# ------------------------------------------------------------------------------- round trips

@pytest.mark.parametrize("storage", STORAGES, ids=["sqlite3", "mcap"])
def test_a_tf_bag_gives_the_trajectory_back(tmp_path: Path, original: Trajectory, storage: StoragePlugin) -> None:
    """Poses to 4 digits, the speech where it was said, and the rate measured from the stamps."""
    got = read_bag(write_bag(tmp_path / "bag", original, storage))
    _same_poses(got, original)
    assert _speech(got) == _speech(original)
    assert got.header.scene == "kitchen" and got.header.user == "mother"
    assert got.header.rate_hz == pytest.approx(original.header.rate_hz, rel=0.01)
    assert got.header.extra["source"] == "bag"


@pytest.mark.parametrize("storage", STORAGES, ids=["sqlite3", "mcap"])
def test_posestamped_topics_in_the_map_frame(tmp_path: Path, original: Trajectory, storage: StoragePlugin) -> None:
    got = read_bag(write_bag(tmp_path / "bag", original, storage, tf=False, world="map"), tf=False, world="map")
    _same_poses(got, original)
    assert _speech(got) == _speech(original)


def test_one_storage_file_is_a_bag_too(tmp_path: Path, original: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", original, StoragePlugin.MCAP)
    _same_poses(read_bag(next(bag.glob("*.mcap"))), original)


@pytest.mark.parametrize(("storage", "tf"), [(StoragePlugin.SQLITE3, True), (StoragePlugin.MCAP, False)],
                         ids=["sqlite3-tf", "mcap-pose"])
def test_the_imported_bag_replays_to_the_same_cds(tmp_path: Path, house: House, original: Trajectory,
                                                  storage: StoragePlugin, tf: bool) -> None:
    """The whole story: walking, speech, pointing, fusion and the robot's plan, CD for CD
    (the speech's end is estimated from its words, as a String has none: the same CDs)."""
    got = read_bag(write_bag(tmp_path / "bag", original, storage, tf=tf), tf=tf)
    want = _cds(house, original)
    assert any(s == "fusion" for s, _ in want) and any(s == "perception" for s, _ in want)
    assert _cds(house, got) == want


def test_time_starts_when_head_and_both_hands_are_tracked(tmp_path: Path, original: Trajectory) -> None:
    """The hands come 10 frames after the head: those frames are dropped, t = 0 after them."""
    bag = write_bag(tmp_path / "bag", original, parts_at=lambda i: ("head",) if i < 10 else ("head", "left", "right"))
    got = read_bag(bag)
    first = original.poses[10].t
    _same_poses(got, dataclasses.replace(original, records=original.poses[10:]), t_shift=first)
    assert _speech(got) == [(round(t - first, 4), s) for t, s in _speech(original)]


def test_speech_keeps_to_the_poses_clock(tmp_path: Path, original: Trajectory) -> None:
    """The recorder's clock 3.7 s ahead of the headset's: the words still come where they were said."""
    got = read_bag(write_bag(tmp_path / "bag", original, StoragePlugin.MCAP, late_ns=3_700_000_000))
    assert _speech(got) == _speech(original)
    _same_poses(got, original)


def test_hands_between_their_samples_are_interpolated(tmp_path: Path, original: Trajectory) -> None:
    """Hands at half the head's rate: every head stamp still has both, each between its two
    nearest samples (within the logger's jitter of the true pose), quaternions unit."""
    bag = write_bag(tmp_path / "bag", original, parts_at=lambda i: ("head",) if i % 2 else ("head", "left", "right"))
    got = read_bag(bag)
    n = len(original.poses) - (len(original.poses) % 2 == 0)  # the last head stamp needs a hand sample after it
    assert len(got.poses) == n
    for i, (a, b) in enumerate(zip(got.poses, original.poses, strict=False)):
        for h in ("left", "right"):
            assert math.dist(a.hands[h].p, b.hands[h].p) < 0.02
            if i % 2:
                assert math.sqrt(sum(v * v for v in a.hands[h].q)) == pytest.approx(1.0, abs=1e-9)
            else:
                assert a.hands[h] == b.hands[h]


def test_grips_come_from_float32_topics(tmp_path: Path) -> None:
    """The mother takes the fridge's handle (12.3 s on): grips held from message to message."""
    breakfast = load_trajectory("breakfast-mother")
    part = dataclasses.replace(breakfast, records=tuple(r for r in breakfast.poses if 12.0 <= r.t < 13.5))
    got = import_bag(write_bag(tmp_path / "bag", part, grips=True), "mother", *FRAMES.values(),
                     grip_left=GRIPS["left"], grip_right=GRIPS["right"])
    assert [r.grips["right"] for r in got.poses] == [r.grips["right"] for r in part.poses]
    assert [r.grips["left"] for r in got.poses] == [r.grips["left"] for r in part.poses]
    assert any(r.grips["right"] > 0.5 for r in got.poses)
    no_grips = import_bag(tmp_path / "bag", "mother", *FRAMES.values())
    assert all(r.grips == {"left": 0.0, "right": 0.0} for r in no_grips.poses)


# ------------------------------------------------------------------------------- bad bags

@pytest.fixture(scope="module")
def short(original: Trajectory) -> Trajectory:
    """The first second, and the words moved into it: enough for every mistake."""
    words = next(r for r in original.records if isinstance(r, SpeechRecord))
    return dataclasses.replace(original, records=(*original.poses[:90], dataclasses.replace(words, t=0.5)))


def _fails(call: Callable[[], object], *needles: str) -> str:
    with pytest.raises(VirbotError) as caught:
        call()
    text = str(caught.value)
    assert "\n" not in text
    for needle in needles:
        assert needle in text, text
    return text


def test_a_missing_frame_names_the_frames_there(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short)
    _fails(lambda: import_bag(bag, "mother", "nose", "left_hand", "right_hand"),
           "bag: no transform to tf frame 'nose' (the head) in /tf", "left_hand, right_hand, vr_head")


def test_a_missing_topic_names_the_topics_there(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short, tf=False)
    _fails(lambda: read_bag(bag, tf=False, speech="/asr/text"), "bag: no topic /asr/text (speech)", "/vr/head")
    _fails(lambda: import_bag(bag, "mother", "/vr/eyes", *list(TOPICS.values())[1:]), "no topic /vr/eyes")
    _fails(lambda: read_bag(bag, tf=True), "bag: no topic /tf")


def test_a_topic_of_the_wrong_type(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short, tf=False)
    _fails(lambda: import_bag(bag, "mother", SPEECH, TOPICS["left"], TOPICS["right"]),
           "topic /speech holds std_msgs/msg/String, not geometry_msgs/msg/PoseStamped (the head's poses)")
    _fails(lambda: read_bag(bag, tf=False, speech=TOPICS["head"]), "not std_msgs/msg/String (speech)")


@pytest.mark.parametrize("make", ["empty folder", "text file", "garbage db3", "garbage mcap", "bad metadata",
                                  "missing"])
def test_not_a_bag(tmp_path: Path, make: str) -> None:
    path = tmp_path / "recording"
    if make == "empty folder":
        path.mkdir()
    elif make == "text file":
        path = tmp_path / "recording.jsonl"
        path.write_text('{"format": "virbot-trajectory"}\n')
    elif make == "garbage db3":
        path = tmp_path / "recording.db3"
        path.write_bytes(b"SQLite format 3\0" + bytes(range(256)) * 8)
    elif make == "garbage mcap":
        path = tmp_path / "recording.mcap"
        path.write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 8)
    elif make == "bad metadata":
        path.mkdir()
        (path / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 5}\n")
    _fails(lambda: import_bag(path, "mother", *FRAMES.values()), f"{path.name}: ")


def test_a_truncated_bag(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short, StoragePlugin.MCAP)
    file = next(bag.glob("*.mcap"))
    file.write_bytes(file.read_bytes()[: file.stat().st_size // 2])
    _fails(lambda: read_bag(bag), "bag: ")


def test_a_nan_pose_names_its_frame_and_stamp(tmp_path: Path, short: Trajectory) -> None:
    def nan(part: str, t: float, v: list[float]) -> list[float]:
        return [math.nan, *v[1:]] if part == "left" and t == short.poses[30].t else v

    bag = write_bag(tmp_path / "bag", short, change=nan)
    _fails(lambda: read_bag(bag), "bag: left holds a value that is not a finite number (tf frame 'left_hand', stamp ")
    bag2 = write_bag(tmp_path / "bag2", short, tf=False, change=nan)
    _fails(lambda: read_bag(bag2, tf=False), "(topic /vr/left_hand, stamp 1766000000.")


def test_poses_outside_the_house_or_not_unit(tmp_path: Path, short: Trajectory) -> None:
    """Centimetres for metres (or another frame) is a pose far out of the house."""
    bag = write_bag(tmp_path / "bag", short, change=lambda p, t, v: [v[0] * 100, *v[1:]] if p == "head" else v)
    _fails(lambda: read_bag(bag), "head at [", "is outside the house", "tf frame 'vr_head'")
    bag2 = write_bag(tmp_path / "bag2", short, change=lambda p, t, v: [*v[:3], 0.0, 0.0, 0.0, 0.0])
    _fails(lambda: read_bag(bag2), "quaternion is not a unit quaternion")


def test_a_frame_given_relative_to_another(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short, world="vr_origin")
    _fails(lambda: read_bag(bag), "tf frame 'vr_head' (the head) in /tf is given relative to vr_origin, not to the "
                                  "world frame 'world'")
    assert len(read_bag(bag, world="vr_origin").poses) == 90
    bag2 = write_bag(tmp_path / "bag2", short, tf=False, world="odom")
    _fails(lambda: read_bag(bag2, tf=False), "topic /vr/head gives poses in frame 'odom', not in the world frame")


def test_no_instant_with_all_three(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short, parts_at=lambda i: ("head",) if i < 45 else ("left", "right"))
    _fails(lambda: read_bag(bag), "no head pose while both hands are tracked (tf frame 'vr_head' from 1766000000.")


def test_a_rate_that_is_not_the_stamps(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short)
    _fails(lambda: read_bag(bag, rate_hz=30.0), "bag: rate_hz is 30, but the head's poses (tf frame 'vr_head') come")
    assert read_bag(bag, rate_hz=90.0).header.rate_hz == 90.0


def test_the_user_and_scene_are_checked(tmp_path: Path, short: Trajectory) -> None:
    bag = write_bag(tmp_path / "bag", short)
    _fails(lambda: import_bag(bag, "robot", *FRAMES.values()), "bag: unknown user 'robot'")
    _fails(lambda: import_bag(bag, "mother", *FRAMES.values(), scene="garage"), "bag: unknown scene 'garage'")


def test_the_records_are_a_trajectory_file(tmp_path: Path, short: Trajectory) -> None:
    """What the import gives saves as a file the reader takes back unchanged."""
    from virbot_vr.house.trajectory import save_trajectory

    got = read_bag(write_bag(tmp_path / "bag", short))
    save_trajectory(got, tmp_path / "got.jsonl")
    again = load_trajectory(tmp_path / "got.jsonl")
    assert [r.to_json() for r in again.records] == [r.to_json() for r in got.records]
    assert isinstance(again.records[0], PoseRecord)


def test_virbot_import_bag_then_replay(tmp_path: Path, original: Trajectory, capsys: pytest.CaptureFixture) -> None:
    """The command line end to end: a bag written by rosbags, imported, checked and replayed;
    the replay perceives and understands as the bundled trajectory's does."""
    bag = write_bag(tmp_path / "bag", original, StoragePlugin.MCAP)
    out = tmp_path / "imported.jsonl"
    assert main(["import-bag", str(bag), "--user", "mother", "--head", FRAMES["head"], "--left", FRAMES["left"],
                 "--right", FRAMES["right"], "--speech", SPEECH, "--out", str(out)]) == 0
    assert capsys.readouterr().out.startswith(f"{out}: 1057 pose records at ")
    assert main(["check", str(out)]) == 0
    capsys.readouterr()

    def cds(trajectory: str) -> list[str]:
        assert main(["replay", trajectory, "--json"]) == 0
        lines = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
        return [o["cd"] for o in lines if o["source"] in ("perception", "language", "fusion") and "cd" in o]

    assert cds(str(out)) == cds("put-that-there")
    assert main(["import-bag", str(bag), "--user", "mother", "--head", "nose", "--left", FRAMES["left"],
                 "--right", FRAMES["right"], "--out", str(out)]) == 2
    assert capsys.readouterr().err.startswith(f"virbot: {bag}")
