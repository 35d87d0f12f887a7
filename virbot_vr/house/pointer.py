"""How people point: the human model the user simulator points with.

A model of the person, not of the robot that reads them, so that a benchmark of pointing
measures perception against behaviour it did not write. Nothing here is shared with
perception (an import contract in ``.importlinter`` keeps the two apart), and the aim is
where a person looks, not where a reader would find the gesture least ambiguous:

- **The sighting line**: people put the fingertip on the line from their sighting eye to the
  target (Herbort & Kunde 2016; Schwind et al., CHI PLAY 2018). The sighting eye is the one on
  the pointing hand's side here (most people's dominant eye on their dominant side), 3.2 cm
  from the middle of the head that a headset tracks.
- **What they aim at**: the middle of what they see of the thing: an object's centre, a
  person's chest, the visible part of a furniture item's top or body, whatever stands on it.
- **The finger** extends the arm: it points along the shoulder-to-fingertip line, not the
  eye's.
- **Errors**: a constant bias per person of about 3 degrees (Bangerter & Oppenheimer 2006), a
  fresh angular jitter per gesture (Breuer et al. 2010 measured a 7.28 degree mean error),
  fingertip tracking noise of about 1.1 cm and 45 ms latency (Quest 2 hand tracking,
  Abdlkarim et al. 2023).
- **The head** turns only part of the way to the target; the eyes do the rest, and a
  headset sees the head.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.geometry import Pose, facing_samples, quat_about, quat_look, segments_blocked, unit
from .model import top_under
from .scene import Scene

SIGHTING_EYE = 0.032
"""Metres from the middle of the head to each eye (half a typical interpupillary distance)."""
SHOULDER = (0.0, 0.18, -0.25)
"""The pointing shoulder from the eyes' middle: ahead, to the hand's side, up (metres)."""


@dataclass(frozen=True)
class PointingHabit:
    """One person's way of pointing. The default is an ideal pointer: the fingertip on the
    line from the middle of the head, the finger along it, no error, the head turned fully:
    what the bundled stories show. :meth:`human` is a person as the literature measures them."""

    jitter: float = 0.0
    """Radians RMS: the angle between each gesture and the sighting line, drawn per gesture."""
    bias: tuple[float, float] = (0.0, 0.0)
    """Radians about the vertical and across: the same for every gesture of this person."""
    sighting_eye: float = 0.0
    """Metres from the head's middle to the eye sighting along the finger (hand's side)."""
    finger_from_shoulder: bool = False
    """Whether the finger points along the arm (shoulder to fingertip) or along the sight line."""
    tip_noise: float = 0.0
    """Metres RMS of the tracked fingertip, each frame."""
    latency: float = 0.0
    """Seconds the tracked hand lags behind the hand."""
    head_share: float = 1.0
    """How much of the turn to the target the head makes (the eyes make the rest)."""
    reach: float = 0.58
    """Metres from the sighting eye to the fingertip, arm out."""

    @classmethod
    def human(cls, rng: np.random.Generator, jitter_deg: float = 7.0, bias_deg: float = 3.0) -> PointingHabit:
        """A person drawn as the literature measures people: the bias's direction and size
        (about ``bias_deg``) are theirs for good, ``jitter_deg`` is each gesture's own."""
        turn = rng.uniform(0.0, 2.0 * math.pi)
        size = math.radians(max(0.0, rng.normal(bias_deg, bias_deg / 3.0)))
        return cls(jitter=math.radians(jitter_deg), bias=(size * math.cos(turn), size * math.sin(turn)),
                   sighting_eye=SIGHTING_EYE, finger_from_shoulder=True, tip_noise=0.011, latency=0.045,
                   head_share=float(rng.uniform(0.5, 0.8)), reach=0.65)


@dataclass(frozen=True)
class Gesture:
    """A pointing gesture held still: the tracked hand's pose and where the head faces."""

    hand: Pose
    """At the fingertip, its x axis along the finger."""
    face: np.ndarray
    """The direction the head faces (unit)."""


def turned(d: np.ndarray, yaw: float, pitch: float) -> np.ndarray:
    """``d`` turned by ``yaw`` about the vertical and ``pitch`` about the horizontal across it."""
    across = np.cross(d, (0.0, 0.0, 1.0))
    if np.linalg.norm(across) < 1e-9:
        across = np.array((0.0, 1.0, 0.0))
    d = Pose.of((0, 0, 0), quat_about(unit(across), pitch)).rotate(d)
    return unit(Pose.of((0, 0, 0), quat_about((0.0, 0.0, 1.0), yaw)).rotate(d))


def off_by(d: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """``d`` turned by a random angle of ``sigma`` radians RMS (``sigma / sqrt 2`` about
    each of two axes across it): how one gesture misses."""
    if not sigma:
        return unit(d)
    s = sigma / math.sqrt(2.0)
    return turned(unit(d), rng.normal(0.0, s), rng.normal(0.0, s))


def point_at(habit: PointingHabit, head: np.ndarray, yaw: float, side: float, goal: np.ndarray,
             rest_face: np.ndarray, rng: np.random.Generator) -> Gesture:
    """The gesture of a person whose eyes' middle is at ``head``, body turned to ``yaw``,
    showing ``goal`` with the hand on ``side`` (+1 left, -1 right of the body)."""
    left = np.array((-math.sin(yaw), math.cos(yaw), 0.0))
    eye = head + side * habit.sighting_eye * left
    sight = turned(unit(goal - eye), *habit.bias)
    d = off_by(sight, habit.jitter, rng)
    tip = eye + habit.reach * d
    if habit.finger_from_shoulder:
        forward = np.array((math.cos(yaw), math.sin(yaw), 0.0))
        shoulder = head + SHOULDER[0] * forward + side * SHOULDER[1] * left + (0.0, 0.0, SHOULDER[2])
        finger = unit(tip - shoulder)
    else:
        finger = d
    to_goal = unit(goal - head)
    face = unit((1.0 - habit.head_share) * unit(rest_face) + habit.head_share * to_goal)
    return Gesture(Pose.of(tip, quat_look(finger)), face)


def seen_middle(scene: Scene, name: str, eye: np.ndarray) -> np.ndarray:
    """The middle of what a person at ``eye`` sees of a furniture item: of its top where
    things are put, else of its body; the point of it seen nearest that middle."""
    f = scene.furniture[name]
    samples = np.vstack([facing_samples(b, eye) for b in scene.part_boxes[name]])
    box = scene.boxes[name]
    c = (np.array(box.lo) + box.hi) / 2
    if f.kind.aim == "top":
        level = top_under(f, (float(c[0]), float(c[1]))) or box.hi[2]
        samples = samples[samples[:, 2] >= level - 0.02]
    lo, hi, owner = scene.part_rows
    others = owner != name
    if len(samples) and others.any():
        samples = samples[~segments_blocked(eye, samples, lo[others], hi[others])]
    if not len(samples):
        return c
    middle = samples.mean(axis=0)
    return samples[int(np.argmin(np.linalg.norm(samples - middle, axis=1)))]
