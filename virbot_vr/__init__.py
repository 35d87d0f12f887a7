"""virbot-vr: the ViRbot human/robot interface, rebuilt in Python.

Conceptual Dependency (CD) structures are the common currency: speech, gestures and the
simulation all become CDs; scripts and the CLIPS planner reason over them.

The API is a :class:`House`: one scene with its simulation, floor map, rule engines,
scripts, language and (when speech is decoded) recogniser, built once and reset cheaply::

    import virbot_vr as vr

    house = vr.House()                                        # the bundled kitchen
    house.understand("robot bring me the milk", speaker="mother").cds
    result = house.say("robot bring me the milk", speaker="mother")   # carried out
    [e.line() for e in result.events]; result.ok; result.world.where("milk")
    house.replay("breakfast-mother").world                    # a recorded user, end to end
    house.ask("where is the newspaper", trajectory="breakfast-mother")[0].text
    session = house.session("mother")                         # many steps, one clock
    session.say("robot go to the kitchen"); session.ask("where is the robot"); session.finish()

Every event is an :class:`Event` whose ``source`` is a :class:`Source`; :func:`parse` reads
a CD from its text form. Mistakes in the user's files or words are a :class:`VirbotError`
(one line). The names are loaded on first use, so ``import virbot_vr`` alone stays cheap
(the CLI's ``virbot understand`` never starts the physics engine).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .app.house import House
    from .app.replay import ReplayResult
    from .app.session import Reply, Session, SessionResult
    from .core.cd import CD, Quote, parse
    from .core.errors import VirbotError
    from .core.events import Event, Source
    from .core.world import WorldState
    from .language.understanding import Choice

__version__ = "0.1.0"

_EXPORTS = {
    "House": "app.house", "Session": "app.session", "SessionResult": "app.session", "Reply": "app.session",
    "ReplayResult": "app.replay", "CD": "core.cd", "Quote": "core.cd", "parse": "core.cd",
    "VirbotError": "core.errors", "Event": "core.events", "Source": "core.events",
    "WorldState": "core.world", "Choice": "language.understanding",
}
"""Public name -> the module (under the package) that defines it."""

__all__ = ["CD", "Choice", "Event", "House", "Quote", "ReplayResult", "Reply", "Session", "SessionResult",
           "Source", "VirbotError", "WorldState", "__version__", "parse"]


def __getattr__(name: str) -> Any:
    """A public name, imported from its module when first asked for (PEP 562)."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'virbot_vr' has no attribute {name!r}")
    return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
