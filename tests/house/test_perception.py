"""Perception on live SAPIEN geometry: pointing names what the ray hits, a door pulled by
its handle gives MOVE then PROPEL, and the renderer draws the house."""

from __future__ import annotations

import numpy as np
import pytest

from virbot_vr.app.house import House
from virbot_vr.app.replay import replay
from virbot_vr.cli import main
from virbot_vr.house.loader import load_scene
from virbot_vr.house.perception import speech_event
from virbot_vr.house.sim import Sim, render_unavailable
from virbot_vr.house.trajectory import SpeechRecord
from virbot_vr.house.usersim import UserSim


def _cds(events) -> list[str]:
    return [str(e.cd) for e in events if e.cd is not None]


@pytest.mark.parametrize("user, start, target", [
    ("mother", "living-room", "tv"), ("mother", "living-room", "father"), ("mother", "living-room", "shelf"),
    ("mother", "living-room", "mail"), ("mother", "kitchen", "fridge"), ("mother", "kitchen", "stove"),
    ("mother", "kitchen", "glass"), ("mother", "dining-room", "dining-table"),
    ("father", "coffee-table", "sofa"),  # the father's own figure is not there when he is the user
])
def test_pointing_names_the_target(house: House, user: str, start: str, target: str) -> None:
    scene = load_scene()
    u = UserSim(scene, user, start, rate_hz=60)
    u.wait(0.3)
    u.point(target)
    cds = _cds(replay(house, u.trajectory()).events)
    assert cds == [f"(ATTEND (ACTOR {user}) (OBJECT hand) (TO {target}))"]


def test_pointing_at_the_floor_names_the_room(house: House) -> None:
    scene = load_scene()
    u = UserSim(scene, "mother", "dining-room", rate_hz=60)
    u.point("dining-room", offset=(0.8, -0.5, -0.9))
    assert _cds(replay(house, u.trajectory()).events) == ["(ATTEND (ACTOR mother) (OBJECT hand) (TO dining-room))"]


def test_hands_at_rest_and_reaching_are_not_pointing(house: House) -> None:
    scene = load_scene()
    u = UserSim(scene, "mother", "kitchen-table", rate_hz=60)
    u.wait(2.0)
    u.grab("glass")
    u.put("kitchen-table", at=(2.6, 5.0))
    cds = _cds(replay(house, u.trajectory()).events)
    assert cds == ["(GRASP (ACTOR mother) (OBJECT glass) (FROM kitchen-table) (TO mother-hands))",
                   "(PTRANS (ACTOR mother) (OBJECT glass) (FROM mother-hands) (TO kitchen-table))"]


def test_cupboard_opens_and_closes(house: House) -> None:
    scene = load_scene()
    u = UserSim(scene, "mother", "cupboard", rate_hz=60, yaw=np.pi / 2)
    u.open("cupboard")
    u.grab("coffee")
    u.put("counter", at=(1.9, 7.5))
    cds = _cds(replay(house, u.trajectory()).events)
    assert cds[:3] == ["(MOVE (ACTOR mother) (OBJECT mother-hands) (TO cupboard-handle))",
                       "(PROPEL (ACTOR mother) (OBJECT cupboard) (FROM mother-hands))",
                       "(GRASP (ACTOR mother) (OBJECT coffee) (FROM cupboard) (TO mother-hands))"]
    assert cds[-1] == "(PTRANS (ACTOR mother) (OBJECT coffee) (FROM mother-hands) (TO counter))"
    assert house.sim.arts["cupboard"].qpos[0] > 1.2


def test_speech_lines_carry_the_nbest_list() -> None:
    e = speech_event(SpeechRecord(3.2, (("robot bring the mail", 0.61), ("robot bring the milk", 0.58))))
    assert e.line() == '3.20 speech "robot bring the mail" 0.61 | "robot bring the milk" 0.58'
    assert e.data["nbest"] == [["robot bring the mail", 0.61], ["robot bring the milk", 0.58]]


def test_raycast_hits_live_geometry(house: House) -> None:
    sim = house.sim
    sim.reset()
    hit = sim.raycast((0.55, 6.5, 1.1), (0.15, 1.0, 0.0))
    assert hit is not None and hit.thing == "fridge" and hit.entity.startswith("fridge/")


def test_render_with_the_real_renderer(house: House, tmp_path) -> None:
    reason = render_unavailable()
    if reason:  # no Vulkan here: the CLI must say so in one line, not crash
        code = main(["snapshot", "--out", str(tmp_path / "x.png")])
        assert code == 2
        return
    sim = Sim(load_scene(), visual=True, shader="trivial")
    for camera in ("kitchen", "house"):
        img = sim.render(camera, 160, 120)
        assert img.shape == (120, 160, 3) and img.dtype == np.uint8
        assert img.std() > 20  # a picture, not a blank
    shots = replay(house, "put-that-there", sim=sim, snapshots=tmp_path / "shots", every=5.0, camera="user",
                   size=(64, 48))
    assert [p.name for p in shots.snapshots] == ["user-0000.00.png", "user-0005.00.png", "user-0010.00.png"]
    assert _cds(shots.events)[-1] == "(ATTEND (ACTOR mother) (OBJECT hand) (TO coffee-table))"
    out = House(visual=True, shader="trivial").snapshot(tmp_path / "k.png", "put-that-there", 9.0, "user", (96, 72))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _angle_to(eye: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    u, v = a - eye, b - eye
    return float(np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1))))


def test_furniture_is_pointed_at_where_it_stands_apart(house: House) -> None:
    """A table is shown by a free stretch of its top, not the plate in its middle; a chair
    beyond a table by its back, which the table does not hide."""
    scene = load_scene()
    u = UserSim(scene, "mother", "kitchen-table")
    eye, things = u.head(), [np.array(o.pose.p) for n, o in scene.objects.items() if o.room == "kitchen"]
    aim, middle = u.aim("kitchen-table"), scene.aim_point("kitchen-table")
    assert min(_angle_to(eye, aim, t) for t in things) > min(_angle_to(eye, middle, t) for t in things) + 3.0
    assert abs(aim[2] - middle[2]) < 0.03  # on the top, where one puts things
    across = UserSim(scene, "mother", "dining-room", xy=(5.5, 5.0))
    eye, seat, chair = across.head(), scene.aim_point("chair"), across.aim("chair")
    assert house.sim.raycast(eye, seat - eye).thing == "dining-table"
    assert house.sim.raycast(eye, chair - eye).thing == "chair"


def test_the_face_steadies_a_rough_gesture(house: House) -> None:
    """With the finger 10 degrees off, the face turned to the target names it more often
    than the finger alone (the face turned away, outside the gaze cone)."""
    scene = load_scene()

    def right(gaze_noise: float) -> int:
        n = 0
        for seed in range(20):
            u = UserSim(scene, "mother", "kitchen-table", rate_hz=60, seed=seed, pointing_noise=10.0,
                        gaze_noise=gaze_noise)
            u.point("glass")
            n += _cds(replay(house, u.trajectory()).events)[:1] == ["(ATTEND (ACTOR mother) (OBJECT hand) (TO glass))"]
        return n
    with_face, finger_alone = right(0.0), right(90.0)
    assert with_face >= finger_alone + 3
