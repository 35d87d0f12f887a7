"""The robot's face (the paper's third interface module) follows the event stream, in the
viewer and on the SAPIEN robot."""

from __future__ import annotations

import numpy as np

from virbot_vr.app.house import House
from virbot_vr.body.face import FACE_HOLD_S, Face
from virbot_vr.core.cd import parse
from virbot_vr.core.events import Event


def test_face_follows_the_stream_and_relaxes() -> None:
    face = Face()
    assert face.see(Event(1.0, "speech", None, '"robot bring the milk" 0.6'))
    assert face.expression == "attentive"
    assert face.see(Event(1.0, "fusion", parse("(ATRANS (ACTOR robot) (OBJECT milk) (TO mother))"), "",
                          {"goal": True}))
    assert face.expression == "content"
    assert not face.at(1.0 + FACE_HOLD_S["content"] / 2)
    assert face.at(1.0 + FACE_HOLD_S["content"]) and face.expression == "neutral"
    asks = parse('(SPEAK (ACTOR robot) (OBJECT "Which one do you mean, the cup or the glass?") (TO mother))')
    assert face.see(Event(9.0, "fusion", asks, "asks: the gestures do not settle it"))
    assert face.expression == "puzzled"


def test_the_sapien_robot_wears_the_expression() -> None:
    sim = House(visual=True).sim
    sim.reset(60.0, "mother")
    assert set(sim.faces) == {"neutral", "attentive", "content", "puzzled"}
    sim.set_robot(2.9, 4.9, 0.3)
    sim.set_face("puzzled")
    shown = {e: np.allclose(ent.pose.p, sim.robot_pose.p, atol=1e-4) for e, ent in sim.faces.items()}
    assert shown == {"neutral": False, "attentive": False, "content": False, "puzzled": True}
    sim.set_robot(1.0, 5.0, 0.0)  # the face rides with the robot
    assert np.allclose(sim.faces["puzzled"].pose.p, sim.robot_pose.p, atol=1e-4)
