"""The public API in one sitting: load the house, understand a sentence, replay a bundled
trajectory, query the world it left, answer a question, and carry out a command.

    .venv/bin/python docs/example.py

tests/app/test_api.py runs this script and checks what it prints.
"""

from __future__ import annotations

import virbot_vr as vr


def main() -> None:
    house = vr.House()  # the bundled kitchen; physics, rule engines and speech start when first needed

    # Words to CDs: nothing moves. "me" is the speaker.
    choice = house.understand("please robot bring me the milk", speaker="mother")
    print("understood:", *choice.cds)

    # A recorded user: perceived, understood, planned and carried out by the robot.
    session = house.replay("put-that-there")
    said = next(e for e in session.events if e.source == vr.Source.LANGUAGE and e.cd is not None)
    fused = next(e for e in session.events if e.source == vr.Source.FUSION)
    print("heard:", said.line())
    print("fused:", fused.line())
    print("replay:", f"{len(session.events)} events, {session.end:.2f} s,", "ok" if session.ok else "not ok")

    # The world the replay left: a value to query.
    world = session.world
    print("world: newspaper at", world.where("newspaper"), "in the", world.room("newspaper"))

    # A question about the house as a trajectory left it.
    (reply,) = house.ask("Where is the newspaper?", trajectory="newspaper-father")
    print("answer:", *reply.lines())

    # One command from the initial state, carried out; its typed result.
    result = house.say("robot go to the kitchen", speaker="mother")
    ended = [e for e in result.events if e.source == vr.Source.PLANNER and e.text.startswith("goal ")]
    print("say:", ended[-1].line(), "|", "ok" if result.ok else "not ok")


if __name__ == "__main__":
    main()
