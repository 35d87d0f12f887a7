"""Long sessions on the real interface, CLIPS fusion, planner and SAPIEN robot: what fusion
reads stays bounded, the robot's queue is bounded and merges repeats, every goal ends with an
event (done, given up, dropped, merged or refused), and the session's clock never goes back.

The figures (memory and cost per command over 10,000 commands) are benchmarks/long_session.py's.
"""

from __future__ import annotations

import json
from pathlib import Path

from virbot_vr.app.house import House
from virbot_vr.app.session import Session
from virbot_vr.body.robot import QUEUE_LIMIT, REFUSAL
from virbot_vr.core.events import Event
from virbot_vr.house.trajectory import resolve
from virbot_vr.mind.interface import MENTIONS

THINGS = ["milk", "bread", "newspaper", "cup", "bowl", "eggs", "coffee", "cereal", "book", "spoon", "glass",
          "keys"]
PLACES = ["kitchen", "living room", "dining room", "fridge", "sofa", "shelf", "counter", "cupboard", "coffee table",
          "kitchen table", "dining table"]
"""Places away from the robot's start (the bedroom): most take more than seconds to reach."""


def say(live: Session, t: float, text: str, speaker: str = "mother") -> None:
    live.heard(Event(t, "speech", None, f'"{text}" 1.00', {"nbest": [[text, 1.0]], "speaker": speaker}))


def nondecreasing(events: tuple[Event, ...]) -> bool:
    return all(a.t <= b.t for a, b in zip(events, events[1:]))


def test_fusion_reads_only_the_last_mentions_and_it_is_still_the_latest(house: House) -> None:
    live = house.session("mother")
    for i in range(3 * MENTIONS):
        say(live, 0.5 * i, f"robot bring the {THINGS[i % 3]}")
    assert len(live.interface.mentioned) == MENTIONS
    last = THINGS[(3 * MENTIONS - 1) % 3]
    say(live, 0.5 * 3 * MENTIONS, "robot bring it")
    live.finish(after_s=1.0)
    fused = [e for e in live.events if e.source == "fusion"]
    assert fused[-1].cd.get("OBJECT") == last and "OBJECT from mentioned" in fused[-1].text
    assert len(live.interface.mentioned) == MENTIONS


def test_the_queue_is_bounded_repeats_merge_and_every_goal_ends_with_a_word(house: House) -> None:
    live = house.session("mother")
    for i, place in enumerate(PLACES):  # faster than any robot works: the queue fills
        say(live, 0.1 * i, f"robot go to the {place}")
    say(live, 2.0, "robot go to the kitchen")  # the same goal again, still waiting: merged
    assert len(live.robot.queue) == QUEUE_LIMIT
    refused = [e for e in live.events if e.source == "say" and "refused" in e.data]
    assert [e.data["refused"] for e in refused] == \
        [f"(PTRANS (ACTOR robot) (OBJECT robot) (FROM bedroom) (TO {p.replace(' ', '-')}))"
         for p in PLACES[QUEUE_LIMIT:]]
    assert all(e.text == REFUSAL and str(e.cd.get("TO")) == "mother" for e in refused)
    assert "NIL" not in REFUSAL
    merged = [e for e in live.events if e.source == "planner" and e.text.startswith("goal merged")]
    assert [str(e.cd.get("TO")) for e in merged] == ["kitchen"]

    live.finish(after_s=3.0)  # too little time for most: each of those is dropped, with its event
    session = live.result()
    goals = [e for e in session.events if e.source == "fusion" and e.data.get("goal")]
    ended = [e for e in session.events if e.source == "planner" and e.text.startswith("goal ")
             and not e.text.startswith("goal merged")]
    assert len(goals) == len(PLACES) + 1 == len(ended) + len(refused) + len(merged)
    dropped = [e for e in ended if e.text.startswith("goal dropped")]
    assert len(dropped) == len(session.dropped) > QUEUE_LIMIT // 2
    assert [str(e.cd) for e in dropped] == [str(cd) for cd in session.dropped]
    assert all(e.data["dropped"] and e.data["ok"] is False for e in dropped)
    assert dropped[0].text == "goal dropped: the session ended: not done after 3 s of work"
    assert not session.robot.busy and nondecreasing(session.events)


def test_a_short_replay_keeps_one_clock(house: House, tmp_path: Path) -> None:
    """The user stops 0.9 s after pointing, before the fusion window closes: time goes on for
    the fusion and then the robot (the planner's clock started at the trajectory's end)."""
    short = tmp_path / "short.jsonl"
    lines = resolve("put-that-there").read_text().splitlines()
    short.write_text("\n".join(lines[:1] + [line for line in lines[1:] if json.loads(line)["t"] <= 9.6]) + "\n")
    session = house.replay(short)
    assert nondecreasing(session.events)
    fused = next(e for e in session.events if e.source == "fusion")
    planned = next(e for e in session.events if e.source == "planner")
    assert fused.line() == ("12.79 fusion (PTRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO coffee-table)) "
                            "(TO from pointing)")  # FROM: the robot has not seen the shelf
    assert planned.t > fused.t > session.replay.duration
    assert not session.dropped and session.robot.results[-1].ok


def test_say_waits_for_the_fusion_window_on_the_same_clock(house: House) -> None:
    session = house.say("robot go there", "mother")
    assert nondecreasing(session.events)
    asks = next(e for e in session.events if e.source == "fusion")
    assert asks.line().startswith("2.00 fusion (SPEAK") and session.events[-1].t >= asks.t
