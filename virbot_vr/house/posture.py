"""How a person stands at rest: the head's tilt and where the hands hang.

The user simulator poses its avatar with these while it acts a story out; a replay with no
trajectory yet (a snapshot of the start) poses the user with :func:`initial_pose`, so it need
not depend on the simulator that makes test input.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.geometry import Pose, quat_about, quat_look, quat_mul, yaw_quat
from .scene import Scene
from .trajectory import HANDS, PoseRecord


def rest_head_q(yaw: float) -> tuple[float, float, float, float]:
    """The head looking ahead: turned by ``yaw``, tilted 10 degrees down."""
    return quat_mul(yaw_quat(yaw), quat_about((0, 1, 0), math.radians(10.0)))


def rest_hand(head: np.ndarray, yaw: float, hand: str, *, carrying: bool, seated: bool, swing: float = 0.0) -> Pose:
    """Where a hand hangs: at the side (swinging when walking), on the lap, or carrying."""
    f, side = np.array((math.cos(yaw), math.sin(yaw), 0.0)), (1.0 if hand == "left" else -1.0)
    left = np.array((-f[1], f[0], 0.0))
    if carrying:
        p = head + 0.38 * f + side * 0.16 * left + (0, 0, -0.55)
        return Pose.of(p, yaw_quat(yaw))
    if seated:
        p = head + 0.30 * f + side * 0.18 * left + (0, 0, -0.55)
        return Pose.of(p, quat_look(f + (0, 0, -0.3)))
    p = head + side * 0.23 * left + (swing * side) * f + (0, 0, -0.80)
    return Pose.of(p, quat_look(0.25 * f + (0, 0, -1.0)))


def initial_pose(scene: Scene, user: str) -> PoseRecord:
    """The user standing (or sitting) where the scene's start puts them, hands at rest."""
    st = scene.start.get(user)
    place = st.at if st else next(iter(scene.places))
    seated = bool(st and st.seated)
    yaw = st.yaw if st else 0.0
    xy = np.array(scene.places[place].xy, dtype=float)
    eye = scene.people[user].eye_height - (scene.avatar.seated_drop if seated else 0.0)
    head = np.array((xy[0], xy[1], eye + 0.0))
    hands = {h: rest_hand(head, yaw, h, carrying=False, seated=seated) for h in HANDS}
    return PoseRecord(0.0, Pose.of(head, rest_head_q(yaw)), hands, {h: 0.0 for h in HANDS})
