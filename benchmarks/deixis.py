"""Deixis in whole sessions, with people pointing as people do: "take this", "what is that"
and "go there" (issue 13, part 4).

Each episode is a trajectory the user simulator acts out (``virbot_vr.house.usersim``, its
people pointing with ``virbot_vr.house.pointer``'s human model: a bias of their own of about
3 degrees, 7 degrees of jitter a gesture, the sighting eye, the finger along the arm, tracking
noise and lag), replayed in the SAPIEN house with the interface and the robot acting, as
``virbot replay`` does. The reader never sees the model (an import contract keeps perception
from it); the outcome is read off the simulation and the robot's words:

- **take this**: the user fetches a thing from where it lies, holds it and says "take this
  to the counter" (or "put this on ..."): right when the thing ends on that furniture.
- **what is that**: the user stands 1 to 3.5 m from a thing or furniture item in sight,
  points at it and asks "what is that?" (words before, during or after the gesture): right
  when the answer names it.
- **go there**: the user points at a furniture item or at the floor of a room (their own,
  or the next one through a doorway) and says "go there": right when the robot ends at the
  furniture's stop, or in the room.

Every episode ends **right**, **asked** (the robot asked which one, or to point again) or
**wrong** (it did something else, or answered with something else). A target with another
thing that the words could mean within 6 degrees of it, seen from the eyes, is *close*: that
is within a person's pointing noise, and asking is a right outcome there. Goals (issue 13):
right >= 95% for each task; wrong <= 2% overall.

Two splits, drawn before anything was tuned on this benchmark: **dev** is the kitchen house
(seed 3), tuned on; **test** is the Tlalpan2026 arena (seed 7927), another house and other
people, never read episode by episode: it prints figures only.

    .venv/bin/python benchmarks/deixis.py [--episodes 30] [--split dev|test|both] [--show N] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import tempfile
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pointing import Bench, house_of  # noqa: E402

from virbot_vr.app.house import House  # noqa: E402
from virbot_vr.core.errors import VirbotError  # noqa: E402
from virbot_vr.core.events import Source  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.core.vocabulary import Role  # noqa: E402
from virbot_vr.house.pointer import PointingHabit  # noqa: E402
from virbot_vr.house.usersim import UserSim  # noqa: E402
from virbot_vr.speech.voices import reply_text  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

SPLITS = {"dev": ("kitchen", 3), "test": ("Tlalpan2026", 7927)}
TASKS = ("take this", "what is that", "go there")
PEOPLE = 8
RATE_HZ = 45.0
CLOSE_DEG = 6.0
"""Closer than this, seen from the eyes, two things are within a person's pointing noise
(a bias of about 3 degrees and 7 of jitter): the robot may ask which."""
RIGHT_MIN, WRONG_MAX = 0.95, 0.02
PHRASES = {
    "take this": ("take this to {}", "put this on {}", "robot, take this to {}", "please put this on {}",
                  "bring this to {}", "carry this to {}"),
    "what is that": ("what is that", "what's that", "robot, what is that", "what is that thing"),
    "go there": ("go there", "go over there", "robot, go there", "move over there", "go to that place"),
}
TIMING = ("during", "before", "after")
"""When the words come: while the arm points, just before it rises, or just after."""


@dataclass(frozen=True)
class Episode:
    task: str
    target: str
    """The thing, furniture item or room meant."""
    words: str
    close: bool
    """Another thing of the target's role lies within :data:`CLOSE_DEG` of it."""
    outcome: str
    """right, asked or wrong."""
    said: str
    where: str
    """Where the thing or the robot ended (the simulation's truth)."""


class Deixis(Bench):
    """One house, its user and what they can point at or hand over in it."""

    def __init__(self, house: House, seed: int) -> None:
        super().__init__(house)
        self.rng = np.random.default_rng(seed)
        self.people = [PointingHabit.human(self.rng) for _ in range(PEOPLE)]
        supports = {self.world.at[o] for o in self.scene.objects if not self.scene.objects[o].inside}
        self.surfaces = sorted(f for f in supports if f in self.scene.furniture
                               and any(p.stop == f for p in self.scene.places.values()))

    def _user(self, start: str, habit: PointingHabit, seed: int, xy=None, yaw=None) -> UserSim:
        return UserSim(self.scene, self.user, start, rate_hz=RATE_HZ, seed=seed, xy=xy, yaw=yaw, habit=habit)

    def _spoken(self, name: str) -> str:
        return self.vocab[name].spoken

    def _close(self, target: str, xy: tuple[float, float], roles: frozenset[Role]) -> bool:
        """Whether another thing of one of ``roles`` lies within :data:`CLOSE_DEG` of the target."""
        eye = np.array((*xy, self.scene.people[self.user].eye_height))
        aim = self.aim(target, eye)
        return any(self.separation(eye, aim, o) < CLOSE_DEG for o in self.names
                   if o != target and set(self.vocab[o].roles) & roles)

    def _replay(self, u: UserSim) -> tuple[list, dict[str, str]]:
        session = self.house.replay(u.trajectory())
        return list(session.events), session.robot.body.truth()

    def _point_and_say(self, u: UserSim, aim: str | np.ndarray, words: str, timing: str) -> None:
        target = aim if isinstance(aim, str) else [float(v) for v in aim]
        if timing == "during":
            u.point(target, seconds=1.2, nbest=[(words, 1.0)])
            return
        if timing == "before":
            u.say([(words, 1.0)])
        u.point(target, seconds=1.2)
        if timing == "after":
            u.say([(words, 1.0)])

    # ------------------------------------------------------------------ the tasks
    def take_this(self, n: int) -> Episode | None:
        rng, scene = self.rng, self.scene
        things = sorted(o for o in scene.objects if not scene.objects[o].inside and self.world.at[o] in self.surfaces)
        thing = things[int(rng.integers(len(things)))]
        source = self.world.at[thing]
        stop = next(p.name for p in scene.places.values() if p.stop == source)
        others = [f for f in self.surfaces if f != source]
        dest = others[int(rng.integers(len(others)))]
        words = PHRASES["take this"][int(rng.integers(len(PHRASES["take this"])))].format(self._spoken(dest))
        u = self._user(scene.start[self.user].at, self.people[int(rng.integers(PEOPLE))], n)
        try:
            u.walk(stop)
            u.grab(thing)
        except VirbotError:
            return None  # out of the simulated person's reach from the stop: no episode
        u.wait(0.5)
        u.say([(words, 1.0)])
        u.wait(1.0)
        events, truth = self._replay(u)
        said = _said(events)
        outcome = "right" if truth.get(thing) == dest else "asked" if _asked(events) else "wrong"
        return Episode("take this", thing, words, False, outcome, said, str(truth.get(thing)))

    def what_is_that(self, n: int) -> Episode | None:
        rng = self.rng
        names = [x for x in self.names if x not in self.scene.start]  # things and furniture
        target = names[int(rng.integers(len(names)))]
        found = self.spot(target, rng)
        if found is None:
            return None
        xy, start = found
        words = PHRASES["what is that"][int(rng.integers(len(PHRASES["what is that"])))]
        timing = TIMING[int(rng.integers(len(TIMING)))]
        u = self._facing(start, xy, target, n)
        self._point_and_say(u, target, words, timing)
        u.wait(1.0)
        events, _ = self._replay(u)
        said = _said(events)
        named = _names(said, self._spoken(target))
        outcome = "asked" if _asked(events) else "right" if named else "wrong"
        return Episode("what is that", target, f"{words} ({timing})", self._close(target, xy, frozenset(Role)),
                       outcome, said, "")

    def go_there(self, n: int) -> Episode | None:
        rng, scene = self.rng, self.scene
        if rng.random() < 0.5:
            furniture = sorted(f for f in scene.furniture if any(p.stop == f for p in scene.places.values()))
            target: str | np.ndarray = furniture[int(rng.integers(len(furniture)))]
            meant = str(target)
            found = self.spot(target, rng)
        else:
            room = scene.rooms[int(rng.integers(len(scene.rooms)))]
            x0, y0, x1, y1 = room.rect
            point = np.array((rng.uniform(x0 + 0.5, x1 - 0.5), rng.uniform(y0 + 0.5, y1 - 0.5), 0.0))
            if any(b.contains((point[0], point[1], 0.05), 0.3) for b in scene.boxes.values()):
                return None
            neighbours = _next_rooms(scene, room.name)
            stand = room.name if not neighbours or rng.random() < 0.5 \
                else neighbours[int(rng.integers(len(neighbours)))]
            target, meant = point, room.name
            found = self.spot(point, rng, stand)
        if found is None:
            return None
        xy, start = found
        words = PHRASES["go there"][int(rng.integers(len(PHRASES["go there"])))]
        timing = TIMING[int(rng.integers(len(TIMING)))]
        u = self._facing(start, xy, target, n)
        self._point_and_say(u, target, words, timing)
        u.wait(1.0)
        events, truth = self._replay(u)
        at = truth.get("robot", "")
        place = scene.places.get(at)
        if meant in scene.furniture:
            right = place is not None and place.stop == meant
        else:
            right = at == meant or (place is not None and place.room == meant)
        outcome = "right" if right else "asked" if _asked(events) else "wrong"
        close = self._close(meant, xy, frozenset({Role.PLACE})) if meant in scene.furniture else False
        return Episode("go there", meant, f"{words} ({timing})", close, outcome, _said(events), at)

    def _facing(self, start: str, xy: tuple[float, float], target: str | np.ndarray, n: int) -> UserSim:
        aim = self.aim(target, np.array((*xy, self.scene.people[self.user].eye_height)))
        yaw = math.atan2(aim[1] - xy[1], aim[0] - xy[0]) + float(self.rng.normal(0, 0.3))
        u = self._user(start, self.people[int(self.rng.integers(PEOPLE))], n, xy=xy, yaw=yaw)
        u.wait(0.2)
        return u


def _next_rooms(scene, room: str) -> list[str]:
    """The rooms a doorway joins to ``room``: the rooms of the places beside its door nodes."""
    out: set[str] = set()
    for door in (p.name for p in scene.places.values() if p.door):
        beside = {scene.places[b if a == door else a].room for a, b, _ in scene.edges if door in (a, b)}
        if room in beside | {scene.places[door].room}:
            out |= beside | {scene.places[door].room}
    return sorted(out - {room})


def _said(events) -> str:
    return " | ".join(t for e in events if (t := reply_text(e)))


def _asked(events) -> bool:
    return any(e.source == Source.FUSION and e.data.get("asks") for e in events)


def _names(said: str, spoken: str) -> bool:
    """Whether ``said`` names the thing (its spoken name, the article aside) as whole words."""
    name = re.sub(r"^(the|a|an)\s+", "", spoken.lower())
    return re.search(rf"\b{re.escape(name)}\b", said.lower()) is not None


def episodes(house: House, seed: int, n: int) -> list[Episode]:
    bench = Deixis(house, seed)
    out: list[Episode] = []
    for make in (bench.take_this, bench.what_is_that, bench.go_there):
        made, tries = 0, 0
        while made < n and tries < 20 * n:
            tries += 1
            e = make(len(out) + tries * 1000)
            if e is not None:
                out.append(e)
                made += 1
    return out


def table(split: str, n: int, show: int, groups: list[FigureGroup] | None = None) -> bool:
    """Print one split's table (and add its figures to ``groups``); whether it meets the goals."""
    bars: list[Bar] = []
    with tempfile.TemporaryDirectory() as work:
        house = house_of(*SPLITS[split], Path(work))
        found = episodes(house, SPLITS[split][1], n)
    print(f"deixis, {split} split ({SPLITS[split][0]}, seed {SPLITS[split][1]}): {len(found)} episodes by "
          f"{PEOPLE} people; right / asked / wrong, and right (close targets: right or asked)")
    ok = True
    for task in TASKS:
        mine = [e for e in found if e.task == task]
        c = Counter(e.outcome for e in mine)
        fine = sum(e.outcome == "right" or (e.close and e.outcome == "asked") for e in mine)
        share = fine / len(mine) if mine else 0.0
        ok &= share >= RIGHT_MIN
        bars.append(Bar(f"{task} ({c['right']}/{c['asked']}/{c['wrong']} of {len(mine)})", 100 * share, "%",
                        100 * RIGHT_MIN, text=f"{share:.1%}"))
        print(f"  {task:<13} {c['right']:>3} / {c['asked']:>3} / {c['wrong']:>3} of {len(mine):<3} "
              f"right {share:6.1%} (goal >= {RIGHT_MIN:.0%}; {sum(e.close for e in mine)} close)")
    wrong = sum(e.outcome == "wrong" for e in found) / max(1, len(found))
    ok &= wrong <= WRONG_MAX
    bars.append(Bar("wrong, all tasks", 100 * wrong, "%", 100 * WRONG_MAX, at_most=True, text=f"{wrong:.1%}"))
    if groups is not None:
        groups.append(FigureGroup(f"{split}: {SPLITS[split][0]}, seed {SPLITS[split][1]}", bars))
    print(f"  wrong {wrong:.1%} (goal <= {WRONG_MAX:.0%}); goals: {'met' if ok else 'MISSED'}")
    if split == "dev":
        for e in [e for e in found if e.outcome != "right" and not (e.close and e.outcome == "asked")][:show]:
            print(f"    {e.task}: {e.target!r} {e.words!r} -> {e.outcome} at {e.where!r}: {e.said[:160]!r}")
    return ok


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--episodes", type=int, default=30, help="episodes per task and split")
    ap.add_argument("--split", choices=("dev", "test", "both"), default="both")
    ap.add_argument("--show", type=int, default=0, help="print up to N dev episodes that were not right")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the tables' figures into this PNG")
    args = ap.parse_args(argv)
    splits = ("dev", "test") if args.split == "both" else (args.split,)
    groups: list[FigureGroup] = []
    ok = [table(s, args.episodes, args.show, groups) for s in splits]
    if args.plot:
        drawn = figures("deixis: right per task (close targets: right or asked)", groups, args.plot, columns=2,
                        subtitle=f"{args.episodes} episodes per task and split by {PEOPLE} people; "
                                 "right / asked / wrong in brackets")
        print(f"plot: {drawn}")
    return 0 if all(ok) else 1


if __name__ == "__main__":
    sys.exit(main())
