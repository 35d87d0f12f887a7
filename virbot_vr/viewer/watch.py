"""The session's simulation seen through a proxy that reports every frame it simulates.

A session steps the :class:`~virbot_vr.house.sim.Sim` in two ways: a user frame (``step``,
the avatar driven to the trajectory's head and hands) and an idle step (``idle``, the robot
working after the user has stopped). The viewers sample the house at both, so they watch the
Sim rather than the replay's ``on_frame`` (which sees user frames only). The proxy adds no
state and changes no call: the event stream is the one the plain Sim gives.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..core.geometry import Pose

UserPose = tuple[Pose, Mapping[str, Pose]]
"""The user's head and hands as a frame gives them to the Sim."""


class Watched:
    """A Sim whose frames are reported; every other attribute is the Sim's own.

    ``on_idle`` hears each idle step after it (the new time). ``before`` hears each frame
    before it is simulated (its time, and the user's head and hands for a user frame, None
    for an idle step): by then everything of the frame before, the robot's acts included, is
    done, so a sampler that reads the Sim there reads one whole frame.
    """

    def __init__(self, sim: Any, on_idle: Callable[[float], None] | None = None,
                 before: Callable[[float, UserPose | None], None] | None = None) -> None:
        self._sim = sim
        self._on_idle = on_idle
        self._before = before

    def __getattr__(self, name: str) -> Any:
        return getattr(self._sim, name)

    def step(self, t: float, head: Pose, hands: Mapping[str, Pose], grips: Mapping[str, float]) -> Any:
        if self._before is not None:
            self._before(t, (head, hands))
        return self._sim.step(t, head, hands, grips)

    def idle(self, dt: float) -> None:
        if self._before is not None:
            self._before(self._sim.t + dt, None)
        self._sim.idle(dt)
        if self._on_idle is not None:
            self._on_idle(self._sim.t)
