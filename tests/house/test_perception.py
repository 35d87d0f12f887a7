"""Perception on live SAPIEN geometry: pointing names what the ray hits, a door pulled by
its handle gives MOVE then PROPEL, and the renderer draws the house."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from virbot_vr.app.house import House
from virbot_vr.app.replay import replay
from virbot_vr.cli import main
from virbot_vr.house.loader import load_scene
from virbot_vr.house.perception import WORDS_PER_S, speech_event
from virbot_vr.house.pointer import SIGHTING_EYE, PointingHabit
from virbot_vr.house.sim import Sim, render_unavailable
from virbot_vr.house.trajectory import SpeechRecord, save_trajectory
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
                       "(PROPEL (ACTOR mother) (OBJECT cupboard) (FROM mother-hands)"
                       " (RESULT (STATE (OBJECT cupboard) (VALUE open))))",
                       "(GRASP (ACTOR mother) (OBJECT coffee) (FROM cupboard) (TO mother-hands))"]
    assert cds[-1] == "(PTRANS (ACTOR mother) (OBJECT coffee) (FROM mother-hands) (TO counter))"
    assert house.sim.arts["cupboard"].qpos[0] > 1.2


def test_speech_lines_carry_the_nbest_list() -> None:
    e = speech_event(SpeechRecord(3.2, (("robot bring the mail", 0.61), ("robot bring the milk", 0.58))))
    assert e.line() == '3.20 speech "robot bring the mail" 0.61 | "robot bring the milk" 0.58'
    assert e.data["nbest"] == [["robot bring the mail", 0.61], ["robot bring the milk", 0.58]]
    assert e.data["end"] == pytest.approx(3.2 + 4 / WORDS_PER_S)  # no end recorded: from the words
    assert speech_event(SpeechRecord(3.2, (("robot come", 1.0),), end=5.0)).data["end"] == 5.0


@pytest.mark.parametrize("recorded_end, fused", [(True, True), (False, False)])
def test_a_gesture_just_after_slow_words_counts_by_when_they_ended(house: House, tmp_path, recorded_end: bool,
                                                                   fused: bool) -> None:
    """Five words said over 6 s, the pointing just after them: within the fusion window after
    the words' recorded end; by an estimate from the words alone the window has closed and
    the robot asks first (the pointing then answers it)."""
    u = UserSim(load_scene(), "mother", "sofa", rate_hz=60)
    u.say([("put the newspaper over there", 1.0)], seconds=6.0)
    u.point("coffee-table", seconds=1.0)
    records = [r if recorded_end or not isinstance(r, SpeechRecord) else dataclasses.replace(r, end=None)
               for r in u.trajectory().records]
    save_trajectory(dataclasses.replace(u.trajectory(), records=tuple(records)), tmp_path / "slow.jsonl")
    fusion = [str(e.cd) for e in house.replay(tmp_path / "slow.jsonl").events if e.source == "fusion"]
    assert fusion[0].startswith("(PTRANS") is fused, fusion
    assert fusion[-1] == "(PTRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO coffee-table))"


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


ARM_POINTER = PointingHabit(sighting_eye=SIGHTING_EYE, finger_from_shoulder=True, reach=0.65)
"""A person pointing without error, the finger along the arm as people's is."""


def _said(events) -> list[str]:
    """What the robot said or asked."""
    return [str(e.cd.get("OBJECT")).strip('"') for e in events
            if e.cd is not None and e.cd.primitive == "SPEAK" and e.cd.get("ACTOR") == "robot"]


def _session(house: House, u: UserSim, tmp_path) -> list:
    path = tmp_path / "t.jsonl"
    save_trajectory(u.trajectory(), path)
    return list(house.replay(path).events)


def test_the_ray_is_the_line_from_the_eyes_to_the_fingertip(house: House, tmp_path) -> None:
    """People sight along the fingertip; their finger points along the arm, some 20 degrees
    off. Perception reads the eye-fingertip line: the mail on the coffee table, seen from
    across the living room, is what "bring me that" asks for."""
    scene = load_scene()
    u = UserSim(scene, "mother", "living-room", rate_hz=60, habit=ARM_POINTER)
    u.wait(0.3)
    finger, sight = u.hands["right"], u.aim("mail") - u.head()
    u.point("mail", nbest=[["robot bring me that", 0.9]])
    pointing = u.hands["right"]
    assert pointing is not finger
    events = _session(house, u, tmp_path)
    attends = [e for e in events if e.cd is not None and e.cd.primitive == "ATTEND"]
    assert attends and dict(attends[0].data["candidates"]).get("mail", 0.0) >= 0.5
    assert "Here is the mail." in _said(events)
    assert np.degrees(np.arccos(np.clip(np.dot(pointing.axis(0), sight / np.linalg.norm(sight)), -1, 1))) > 15.0


def test_pointing_between_two_close_things_asks(house: House, tmp_path) -> None:
    """The onions and the food on the counter, under 2 degrees apart from where the mother
    stands: she points at the onions and the robot asks which she means."""
    scene = load_scene()
    u = UserSim(scene, "mother", "kitchen", rate_hz=60, xy=(0.52, 5.61), habit=ARM_POINTER)
    u.wait(0.3)
    u.point("onions", nbest=[["robot bring me that", 0.9]])
    said = _said(_session(house, u, tmp_path))
    assert any(s.startswith("Which one do you mean") and "the onions" in s for s in said), said



def test_snapshot_takes_many_cameras_and_times_in_one_call(tmp_path, capsys) -> None:
    """One build, one replay: every camera at every time, named CAMERA-SECONDS.png; a time's
    picture is the one a call asking for that time alone gives."""
    if render_unavailable():
        return  # test_render_with_the_real_renderer checks the one-line refusal
    out = tmp_path / "shots"
    assert main(["snapshot", "--trajectory", "put-that-there", "--camera", "kitchen", "--camera", "user",
                 "--at", "2", "--at", "9", "--size", "64x48", "--shader", "trivial", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["kitchen-0002.00.png", "kitchen-0009.00.png",
                                                     "user-0002.00.png", "user-0009.00.png"]
    assert f"# 4 pictures in {out}" in capsys.readouterr().err
    assert (out / "user-0002.00.png").read_bytes() != (out / "user-0009.00.png").read_bytes()  # she walked
    alone = tmp_path / "alone.png"
    assert main(["snapshot", "--trajectory", "put-that-there", "--camera", "user", "--at", "9", "--size", "64x48",
                 "--shader", "trivial", "--out", str(alone)]) == 0
    assert alone.read_bytes() == (out / "user-0009.00.png").read_bytes()
    assert main(["snapshot", "--trajectory", "put-that-there", "--at", "99", "--out", str(tmp_path / "late.png")]) == 2
    assert "after the trajectory's end (11.73 s)" in capsys.readouterr().err
    assert main(["snapshot", "--camera", "kitchen", "--camera", "house", "--out", str(tmp_path / "x.png")]) == 2
    assert "2 pictures go into a folder" in capsys.readouterr().err
