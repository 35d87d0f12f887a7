"""The human pointing model of the user simulator: the fingertip on the sighting eye's line,
the finger along the arm, a person's own bias, the head turning part of the way."""

from __future__ import annotations

import math

import numpy as np

from virbot_vr.core.geometry import unit
from virbot_vr.house.loader import load_scene
from virbot_vr.house.pointer import SIGHTING_EYE, PointingHabit, point_at, seen_middle

HEAD = np.array((1.0, 1.0, 1.6))
GOAL = np.array((3.0, 1.5, 0.9))
REST = np.array((1.0, 0.0, -0.17))


def _degrees(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.acos(float(np.clip(unit(a) @ unit(b), -1.0, 1.0))))


def test_the_fingertip_is_on_the_sighting_eyes_line() -> None:
    habit = PointingHabit(sighting_eye=SIGHTING_EYE, finger_from_shoulder=True, head_share=0.6)
    g = point_at(habit, HEAD, 0.0, -1.0, GOAL, REST, np.random.default_rng(0))
    eye = HEAD + (0.0, -SIGHTING_EYE, 0.0)  # the right hand's side, facing +x
    tip = np.asarray(g.hand.p)
    assert _degrees(tip - eye, GOAL - eye) < 0.01
    assert _degrees(tip - HEAD, GOAL - HEAD) > 1.0  # the head's middle is off that line
    assert _degrees(g.hand.axis(0), GOAL - eye) > 15.0  # the finger points along the arm
    turn = _degrees(REST, GOAL - HEAD)
    assert 0.3 * turn < _degrees(g.face, REST) < 0.8 * turn  # the head turns part of the way


def test_a_persons_bias_is_theirs_and_each_gesture_jitters() -> None:
    rng = np.random.default_rng(3)
    person = PointingHabit.human(rng, jitter_deg=0.0)
    a, b = (point_at(person, HEAD, 0.0, -1.0, GOAL, REST, rng).hand.p for _ in range(2))
    assert np.allclose(a, b)  # no jitter: the same gesture, off by the same bias
    sizes = [math.degrees(math.hypot(*PointingHabit.human(rng).bias)) for _ in range(300)]
    assert 2.5 < float(np.mean(sizes)) < 3.5  # about 3 degrees (Bangerter & Oppenheimer 2006)
    shaky = PointingHabit.human(np.random.default_rng(3), jitter_deg=7.0)
    c, d = (point_at(shaky, HEAD, 0.0, -1.0, GOAL, REST, rng).hand.p for _ in range(2))
    assert not np.allclose(c, d)


def test_people_aim_at_the_middle_of_what_they_see_of_a_table() -> None:
    scene = load_scene()
    eye = np.array((*scene.places["kitchen-table"].xy, 1.6))
    middle = seen_middle(scene, "kitchen-table", eye)
    assert abs(middle[2] - scene.aim_point("kitchen-table")[2]) < 0.03  # on the top
    box = scene.boxes["kitchen-table"]
    assert all(box.lo[i] <= middle[i] <= box.hi[i] for i in (0, 1))
