"""People with attributes: the words that describe them and how each figure is built.

The atoms (poses, gestures, colours, garments) are the keys of the shared lexicon's
``[describe.pose]``, ``[describe.gesture]``, ``[describe.colour]`` and ``[describe.garment]``
tables (docs/gpsr.md): one list, read here, never typed again. A person with clothing is drawn
from primitives: legs, a torso in the clothing's colour whose length and girth the garment
sets (a coat longer than a t-shirt), sleeves to the elbow or the wrist, a head, and two arms
on shoulder pivots that the gesture turns (raised, pointing to one side, waving). Sitting
folds the legs onto a seat; lying is the standing figure laid along a bed. No sapien here:
:mod:`.sim` and the viewer build bodies from these values.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path

from ..core.files import data_path, load_toml
from ..core.geometry import Pose, quat_about, quat_mul
from .model import Clothing, Colour, Figure, Limb, Part

DESCRIBED = ("pose", "gesture", "colour", "garment")
"""The [describe] tables whose atoms a scene's people use."""

COLOUR_RGB: Mapping[str, Colour] = {
    "blue": (0.15, 0.30, 0.80), "yellow": (0.95, 0.85, 0.15), "black": (0.08, 0.08, 0.09),
    "white": (0.95, 0.95, 0.95), "red": (0.80, 0.10, 0.10), "orange": (0.95, 0.50, 0.10),
    "gray": (0.50, 0.50, 0.52), "green": (0.15, 0.60, 0.20), "brown": (0.45, 0.28, 0.12),
    "pink": (0.95, 0.55, 0.70), "purple": (0.50, 0.20, 0.65),
}
"""How a colour atom is drawn (RGB 0..1); every colour of the lexicon has one (a test says so)."""

GARMENT_SHAPE: Mapping[str, tuple[float, float, float, bool]] = {
    "t-shirt": (0.55, 0.34, 0.20, False), "shirt": (0.60, 0.34, 0.20, True),
    "blouse": (0.58, 0.32, 0.20, False), "sweater": (0.60, 0.38, 0.24, True),
    "jacket": (0.68, 0.40, 0.26, True), "coat": (0.95, 0.42, 0.27, True),
}
"""Garment -> (torso length below the shoulders, width, depth, long sleeves), metres."""

GESTURE_ARM: Mapping[str, tuple[str, float]] = {
    "waving": ("right", -135.0), "raising-left-arm": ("left", 170.0), "raising-right-arm": ("right", -170.0),
    "pointing-left": ("left", 90.0), "pointing-right": ("right", -90.0),
}
"""Gesture -> (the arm, degrees it turns about the person's forward axis from hanging)."""

TROUSERS: Colour = (0.20, 0.22, 0.28)
HIPS = 0.55
"""Shoulders to hips, metres."""
ARM = 0.62
"""Shoulder to fingertips, metres."""
HIP_ABOVE_SEAT = 0.07
"""The hip joint over the seat a person sits on, metres."""
LYING_ABOVE = 0.14
"""A lying figure's back-to-front middle over the mattress, metres."""


@lru_cache(maxsize=4)
def _atoms(path: Path) -> dict[str, tuple[str, ...]]:
    data, _ = load_toml(path)
    describe = data.get("describe", {})
    return {k: tuple(describe.get(k, {})) for k in DESCRIBED}


def atoms() -> dict[str, tuple[str, ...]]:
    """pose/gesture/colour/garment -> its atoms, in the lexicon's order."""
    return dict(_atoms(data_path("scenes", "lexicon.toml")))


def figure(eye_height: float, head_radius: float, skin: Colour, clothing: Clothing, pose: str, gesture: str,
           seat_height: float = 0.45) -> Figure:
    """A person with clothing in the frame on the floor under them (x forward, z up): standing
    (or lying: the same figure, laid down by its pose in the world), or sitting with the hips
    ``seat_height`` over the floor."""
    length, width, depth, long_sleeves = GARMENT_SHAPE[clothing.garment]
    cloth = COLOUR_RGB[clothing.colour]
    r = head_radius
    sitting = pose == "sitting"
    hips = seat_height + HIP_ABOVE_SEAT if sitting else eye_height - r - 0.14 - HIPS
    shoulders = hips + HIPS
    eye = shoulders + 0.14 + r
    body: list[Part] = [Part("sphere", (0.0, 0.0, eye), (2 * r,) * 3, skin)]
    top = shoulders + 0.04
    if sitting:
        torso = min(length + 0.04, HIPS + 0.04 + HIP_ABOVE_SEAT)
        thigh = 0.46
        for y in (-0.09, 0.09):
            body += [Part("box", (thigh / 2 - 0.02, y, hips), (thigh, 0.14, 0.14), TROUSERS),
                     Part("box", (thigh - 0.06, y, hips / 2), (0.14, 0.14, hips), TROUSERS)]
        if length > HIPS + 0.1:  # a coat over the lap
            body.append(Part("box", (0.18, 0.0, hips + 0.02), (0.34, width, 0.17), cloth))
    else:
        torso = length + 0.04
        body += [Part("box", (0.0, y, hips / 2), (0.14, 0.14, hips), TROUSERS) for y in (-0.09, 0.09)]
    body.append(Part("box", (0.0, 0.0, top - torso / 2), (depth, width, torso), cloth))
    sleeve = 0.56 if long_sleeves else 0.26
    arm = (Part("box", (0.0, 0.0, -sleeve / 2), (0.10, 0.10, sleeve), cloth),
           *((Part("box", (0.0, 0.0, -(sleeve + 0.56) / 2), (0.085, 0.085, 0.56 - sleeve), skin),) if sleeve < 0.56
             else ()),
           Part("box", (0.0, 0.0, -ARM + 0.05), (0.05, 0.08, 0.10), skin))
    raised_side, angle = GESTURE_ARM.get(gesture, ("", 0.0))
    limbs = []
    for side, y in (("left", width / 2 + 0.06), ("right", -width / 2 - 0.06)):
        if side == raised_side and pose == "lying" and gesture != "waving" and abs(angle) > 120.0:
            q = quat_about((0.0, 1.0, 0.0), math.radians(-90.0))  # raised to the ceiling, not past the head
        elif side == raised_side:
            q = quat_about((1.0, 0.0, 0.0), math.radians(angle))
        elif sitting:  # hands on the lap
            q = quat_about((0.0, 1.0, 0.0), math.radians(-60.0))
        else:
            q = (1.0, 0.0, 0.0, 0.0)
        limbs.append(Limb(side, Pose.of((0.0, y, shoulders), q), arm))
    return Figure(tuple(body), tuple(limbs), (0.0, 0.0, shoulders - 0.15))


def lying_rotation(along_x: bool) -> tuple[float, float, float, float]:
    """The turn that lays a standing figure on its back along a bed's x (else y) axis, the
    head towards +x (+y, the headboard): its up to the bed's axis, its front to the ceiling."""
    face_up = quat_about((math.sqrt(0.5), 0.0, math.sqrt(0.5)), math.pi)  # x (front) to +z, z (up) to +x
    return face_up if along_x else quat_mul(quat_about((0.0, 0.0, 1.0), math.pi / 2), face_up)
