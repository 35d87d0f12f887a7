"""The robot's episodic memory: every act it knows of, with when and how it knows it (a
:class:`~virbot_vr.core.beliefs.How`).

The interface notes each event of the stream as it passes (:meth:`Memory.note`): what
perception saw people do (``perceived``), what the robot itself did (``done``: each step the
body carried out, and each goal it finished), what people told it (``told``). Questions about what
happened are answered from it, saying how the robot knows and when; what scripts infer stays
with the scripts (:mod:`~virbot_vr.mind.scripts`), which the answers consult after it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..core.beliefs import How
from ..core.cd import CD, NIL, Quote, match
from ..core.events import Event, Source


@dataclass(frozen=True)
class Episode:
    t: float
    cd: CD
    how: How


@dataclass
class Memory:
    """Acts in time order, the goal the robot works on, and who perception watches."""

    watched: frozenset[str] = frozenset()
    """The people perception tracks (the VR user): what it never saw them do, they did not do."""
    episodes: list[Episode] = field(default_factory=list)
    goal: CD | None = None
    """The goal under way, None when the robot is idle."""
    _step: CD | None = None
    """The planner's step the body is carrying out."""
    _acted: bool = False
    """Whether the body did anything for the goal under way (one already done needs nothing)."""

    def note(self, e: Event) -> None:
        """One event of the stream: kept if it says something happened."""
        if e.source == Source.PERCEPTION and e.cd is not None and e.cd.primitive not in ("LOC", "STATE"):
            self.episodes.append(Episode(e.t, e.cd, How.PERCEIVED))
        elif e.source == Source.PLANNER:
            if e.cd is not None and e.text == "goal":
                self.goal, self._acted = e.cd, False
            elif e.cd is not None and not e.text:
                self._step = e.cd
            elif e.text.startswith("goal "):  # done, given up, dropped
                if e.data.get("ok") and self.goal is not None and self._acted:
                    self.episodes.append(Episode(e.t, self.goal, How.DONE))
                self.goal = None
        elif e.source == Source.ROBOT and self._step is not None:
            if e.data.get("ok"):
                self.episodes.append(Episode(e.t, self._step, How.DONE))
                self._acted = True
            self._step = None

    def heard(self, t: float, speaker: str, said: str) -> None:
        """Words someone said to the robot, as understood (the hypothesis chosen)."""
        self.episodes.append(Episode(t, CD.of("SPEAK", actor=speaker, object=Quote(said), to="robot"), How.TOLD))

    def find(self, pattern: CD) -> Episode | None:
        """The latest act ``pattern`` describes (NIL in it: anything)."""
        for ep in reversed(self.episodes):
            if ep.cd.primitive == pattern.primitive and match(pattern, ep.cd) is not None:
                return ep
        return None

    def last_act(self, actor: str) -> Episode | None:
        """The latest act of ``actor`` the robot saw or did (told ones are no acts)."""
        return next((ep for ep in reversed(self.episodes)
                     if ep.how != How.TOLD and ep.cd.get("ACTOR") == actor), None)

    def sees(self, actor: str) -> bool:
        """Whether the robot would know of ``actor``'s acts: its own, or a watched person's."""
        return actor == "robot" or actor in self.watched


def question_pattern(question: CD) -> CD:
    """A question's act as a pattern: MODE dropped, what was left open or is asked (``?``)
    matching anything."""
    return CD(question.primitive, tuple((n, v) for n, v in question.slots if n != "MODE" and v not in (NIL, "?")))
