"""The robot's facial expressions: the paper's third human/robot interface module.

The face follows the event stream: attentive while the user speaks, content when a command is
understood or done, puzzled when the robot has to ask again; each holds a while, then the
face goes back to neutral. The viewer and the SAPIEN robot both show it.
"""

from __future__ import annotations

from ..core.events import Event

FACE_HOLD_S = {"attentive": 2.5, "content": 4.0, "puzzled": 5.0}
"""How long each expression holds before the face goes back to neutral, seconds."""
EXPRESSIONS = ("neutral", "attentive", "content", "puzzled")


def expression_after(event: Event) -> str | None:
    """The face an event asks for, or None when it leaves the face as it is.

    Speech heard: attentive. A command understood (a fusion or script goal, the planner
    taking a goal) or carried out: content. The robot asking again (a SPEAK by the robot that is a
    question, fusion asking which one is meant, a goal given up): puzzled.
    """
    cd = event.cd
    if event.source == "speech":
        return "attentive"
    if cd is not None and cd.primitive == "SPEAK" and str(cd.get("ACTOR")) == "robot":
        said = str(cd.get("OBJECT"))
        return "puzzled" if "?" in said or event.text.startswith("asks") else None
    if event.source == "fusion" and event.text.startswith("asks"):
        return "puzzled"
    if event.source in ("fusion", "script") and event.data.get("goal"):
        return "content"
    if event.source == "planner" and (cd is not None and event.text == "goal" or event.text.startswith("goal done")):
        return "content"
    if event.source == "planner" and event.text.startswith("goal given up"):
        return "puzzled"
    return None


class Face:
    """The expression now, from the events seen so far."""

    def __init__(self) -> None:
        self.expression = "neutral"
        self.until = 0.0

    def see(self, event: Event) -> bool:
        """Take one event; True when the expression changed."""
        new = expression_after(event)
        if new is None:
            return False
        changed = new != self.expression
        self.expression, self.until = new, event.t + FACE_HOLD_S.get(new, 0.0)
        return changed

    def at(self, t: float) -> bool:
        """Let time pass; True when the face went back to neutral."""
        if self.expression != "neutral" and t >= self.until:
            self.expression = "neutral"
            return True
        return False
