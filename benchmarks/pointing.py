"""Pointing with a human model: simulated people point at things as people do
(``virbot_vr.house.pointer``: the sighting eye, a bias of their own of about 3 degrees, each
gesture's jitter, the finger along the arm, 1.1 cm of fingertip tracking noise and 45 ms of
lag, the head turned part of the way); perception reads each gesture in SAPIEN and fusion
fills the slot of a command that needs the target's role ("bring me that" for an object,
"go there" for a furniture item, "give it to them" for a person). Each gesture ends one of:

- **right**: the slot filled with the target;
- **asked**: the robot asked, naming the target among the two it could not tell apart (or
  asked to point again);
- **wrong**: the slot filled with something else: the error that matters.

The figures are by jitter (the RMS angle of each gesture off the sighting line) and by the
target's separation: the angle, from the eyes, between what the person aims at and the
nearest other thing of the same role in sight (objects: their middles, people: their chests,
furniture: the middle of what is seen of it). The generator aims with the human model; the
reader never sees it (an import contract keeps perception from importing it).

Two splits, written before perception was tuned on this model: **dev** is the kitchen house
(seed 1), tuned on; **test** is the Tlalpan2026 arena (seed 7919), another house, another
draw of people and spots, never read item by item: it prints figures only.

Goals (issue 17): wrong commits <= 2% at every jitter; targets more than 6 degrees from any
other thing right or asked in >= 98% at 7 degrees; pairs under 3 degrees apart ask in >= 90%.

    .venv/bin/python benchmarks/pointing.py [--trials 120] [--split dev|test|both] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from virbot_vr.app.house import House  # noqa: E402
from virbot_vr.core.cd import parse  # noqa: E402
from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.core.geometry import facing_samples  # noqa: E402
from virbot_vr.core.vocabulary import Role  # noqa: E402
from virbot_vr.house.arena_scene import import_arena_scene  # noqa: E402
from virbot_vr.house.pointer import PointingHabit, seen_middle  # noqa: E402
from virbot_vr.house.usersim import UserSim  # noqa: E402
from virbot_vr.mind.fusion import Timed  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402

JITTER_DEGREES = (1.0, 3.0, 5.0, 7.0)
BUCKETS = ((0.0, 3.0, "< 3°"), (3.0, 6.0, "3-6°"), (6.0, 10.0, "6-10°"), (10.0, 181.0, "> 10°"))
RATE_HZ = 45.0
PEOPLE = 8
"""Simulated people per split, each with a bias and head turn of their own."""
ARENA = ROOT / "benchmarks" / "data" / "gpsr" / "arenas" / "Tlalpan2026"
SPLITS = {"dev": ("kitchen", 1), "test": ("Tlalpan2026", 7919)}
WRONG_MAX, ISOLATED_MIN, CLOSE_ASK_MIN = 0.02, 0.98, 0.90


@dataclass(frozen=True)
class Trial:
    target: str
    role: Role
    xy: tuple[float, float]
    start: str
    person: int
    separation: float
    """Degrees from the target's aim to the nearest other thing of its role in sight."""


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    c = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


class Bench:
    """One house, its user and the things one can point at in it."""

    def __init__(self, house: House) -> None:
        self.house, self.scene, self.sim = house, house.scene, house.sim
        self.vocab = house.language.vocabulary
        self.user = "mother" if "mother" in self.scene.people else "user"
        self.world = self.scene.initial_world()
        others = [p for p in self.scene.people if p != self.user and p in self.scene.start]
        self.names = sorted(self.scene.furniture) + sorted(self.scene.objects) + others

    def aim(self, name: str | np.ndarray, eye: np.ndarray) -> np.ndarray:
        """Where the human model aims at ``name`` (or a point of the house) from ``eye``."""
        if not isinstance(name, str):
            return np.asarray(name, dtype=float)
        if name in self.scene.furniture:
            return seen_middle(self.scene, name, eye)
        if name in self.scene.objects:
            return np.array(self.scene.objects[name].pose.p)
        return np.array(self.scene.figure_pose(name).transform(self.scene.chest(name)))

    def seen(self, eye: np.ndarray, name: str | np.ndarray, point: np.ndarray) -> bool:
        hit = self.sim.raycast(eye, point - eye, float(np.linalg.norm(point - eye)) + 0.3)
        if hit is None:
            return False
        met = isinstance(name, str) and hit.thing == name
        return met or float(np.linalg.norm(np.subtract(hit.point, point))) < 0.1

    def separation(self, eye: np.ndarray, aim: np.ndarray, other: str) -> float:
        """Degrees from ``aim`` to the nearest point of ``other`` in sight (objects and people
        by their middles; a furniture item by its faces); 180 when it is out of sight."""
        if other in self.scene.furniture:
            points = np.vstack([facing_samples(b, eye, n=5, inset=0.02) for b in self.scene.part_boxes[other]])
        else:
            points = self.aim(other, eye)[None, :]
        for a, i in sorted((_angle(aim - eye, p - eye), i) for i, p in enumerate(points)):
            if a > 45.0:
                break
            if self.seen(eye, other, points[i]):
                return a
        return 180.0

    def spot(self, target: str | np.ndarray, rng: np.random.Generator,
             room: str | None = None) -> tuple[tuple[float, float], str] | None:
        """Where a person may stand to point at ``target`` (a name, or a point of the house
        in ``room``): a free spot of the target's room 1 to 3.5 m from it, in sight, not
        steeply below; and a place node of that room to start from. None when none is found."""
        scene = self.scene
        eye_h = scene.people[self.user].eye_height
        obj = scene.objects.get(target) if isinstance(target, str) else None
        if obj is not None and obj.inside:
            return None  # behind a door
        if room is None:
            assert isinstance(target, str), "a point's room must be given"
            room = scene.room_at(*self.aim(target, np.zeros(3))[:2]) if target in scene.start \
                else (obj.room if obj else scene.furniture[target].room)
        rect = next((r.rect for r in scene.rooms if r.name == room), None)
        starts = [p.name for p in scene.places.values() if p.room == room and not p.stop and not p.door]
        if rect is None or not starts:
            return None
        for _ in range(60):
            x0, y0, x1, y1 = rect
            xy = (float(rng.uniform(x0 + 0.4, x1 - 0.4)), float(rng.uniform(y0 + 0.4, y1 - 0.4)))
            eye = np.array((*xy, eye_h))
            if any(b.contains((*xy, 1.0), 0.25) for b in scene.boxes.values()):
                continue
            aim = self.aim(target, eye)
            dist = float(np.linalg.norm(aim - eye))
            if not 1.0 <= dist <= 3.5 or math.degrees(math.asin((eye[2] - aim[2]) / dist)) > 55.0:
                continue
            if self.seen(eye, target, aim):
                return xy, starts[0]
        return None

    def trials(self, n: int, rng: np.random.Generator) -> list[Trial]:
        self.sim.reset()
        out = list[Trial]()
        eye_h = self.scene.people[self.user].eye_height
        while len(out) < n:
            target = self.names[int(rng.integers(len(self.names)))]
            found = self.spot(target, rng)
            if found is None:
                continue
            xy, start = found
            eye = np.array((*xy, eye_h))
            aim = self.aim(target, eye)
            role = self.vocab[target].role
            seps = [self.separation(eye, aim, o) for o in self.names if o != target and self.vocab[o].role == role]
            out.append(Trial(target, role, xy, start, int(rng.integers(PEOPLE)), min(seps, default=180.0)))
        return out

    def command(self, role: Role) -> str:
        if role == Role.OBJECT:
            return f"(ATRANS (ACTOR robot) (OBJECT NIL) (FROM NIL) (TO {self.user}))"
        if role == Role.PERSON:
            thing = sorted(self.scene.objects)[0]
            return f"(ATRANS (ACTOR robot) (OBJECT {thing}) (FROM NIL) (TO NIL))"
        return "(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL) (TO NIL))"

    def outcome(self, tr: Trial, habit: PointingHabit, seed: int) -> str:
        """right, asked or wrong."""
        aim = self.aim(tr.target, np.array((*tr.xy, self.scene.people[self.user].eye_height)))
        yaw = math.atan2(aim[1] - tr.xy[1], aim[0] - tr.xy[0]) + float(np.random.default_rng(seed).normal(0, 0.3))
        u = UserSim(self.scene, self.user, tr.start, rate_hz=RATE_HZ, seed=seed, xy=tr.xy, yaw=yaw, habit=habit)
        u.wait(0.2)
        u.point(tr.target, seconds=1.2)
        events = self.house.perceive(u.trajectory()).events
        gestures = [Timed(e.t, e.cd, tuple((str(n), float(w)) for n, w in e.data.get("candidates", ())))
                    for e in events if e.cd is not None and e.cd.primitive == "ATTEND"]
        end = u.t
        fused = self.house.fusion.fuse(parse(self.command(tr.role)), end - 1.0, end, self.user, gestures, self.world)
        if fused.asked:
            return "asked"
        slot = "object" if tr.role == Role.OBJECT else "to"
        got = {s: v for s, v, how in fused.filled if how == "pointing"}.get(slot)
        return "right" if got == tr.target else "wrong"


def habits(seed: int) -> list[PointingHabit]:
    rng = np.random.default_rng(seed)
    return [PointingHabit.human(rng) for _ in range(PEOPLE)]


def run(bench: Bench, trials: Sequence[Trial], jitter: float, seed: int) -> list[tuple[Trial, str]]:
    people = [replace(h, jitter=math.radians(jitter)) for h in habits(seed)]
    return [(tr, bench.outcome(tr, people[tr.person], seed * 100_003 + i)) for i, tr in enumerate(trials)]


def _cell(results: Sequence[tuple[Trial, str]], lo: float, hi: float) -> str:
    c = Counter(o for t, o in results if lo <= t.separation < hi)
    total = sum(c.values())
    return f"{c['right']:>5}/{c['asked']:>3}/{c['wrong']:>3} of {total:<3}" if total else f"{'-':>17}"


def _share(results: Sequence[tuple[Trial, str]], lo: float, hi: float, *outcomes: str) -> float:
    """The share of the gestures at separations from lo to hi that ended in one of ``outcomes``
    (1.0 when there is none: no goal to miss)."""
    among = [o for t, o in results if lo <= t.separation < hi]
    return sum(o in outcomes for o in among) / len(among) if among else 1.0


def house_of(name: str, seed: int, work: Path) -> House:
    """The kitchen house, or the arena imported into ``work`` with ``seed`` (its people and spots)."""
    if name == "kitchen":
        return House()
    out = work / name
    import_arena_scene(ARENA, out, ARENA / "maps" / "layout.toml", seed)
    return House(str(out))


def table(split: str, n: int, groups: list[FigureGroup] | None = None) -> bool:
    """Print one split's table (and add its figures to ``groups``); whether it meets the goals."""
    bars: list[Bar] = []
    with tempfile.TemporaryDirectory() as work:
        house = house_of(*SPLITS[split], Path(work))
        bench = Bench(house)
        seed = SPLITS[split][1]
        trials = bench.trials(n, np.random.default_rng(seed))
        roles = Counter(t.role.value for t in trials)
        print(f"pointing, {split} split ({SPLITS[split][0]}, seed {seed}): {len(trials)} gestures by {PEOPLE} "
              f"people ({', '.join(f'{k} {v}' for k, v in sorted(roles.items()))}); right / asked / wrong")
        print(f"{'jitter':>7} " + " ".join(f"{label:>17}" for _, _, label in BUCKETS) + f" {'all':>17}")
        ok = True
        for jitter in JITTER_DEGREES:
            results = run(bench, trials, jitter, seed)
            print(f"{jitter:>6.0f}° " + " ".join(_cell(results, lo, hi) for lo, hi, _ in (*BUCKETS, (0.0, 181.0, ""))))
            wrong = _share(results, 0.0, 181.0, "wrong")
            isolated = _share(results, 6.0, 181.0, "right", "asked")
            close = _share(results, 0.0, 3.0, "asked")
            alone = _share(results, 6.0, 181.0, "right")
            ok &= wrong <= WRONG_MAX and (jitter != 7.0 or isolated >= ISOLATED_MIN) and close >= CLOSE_ASK_MIN
            bars += [Bar(f"{jitter:.0f} deg: wrong", 100 * wrong, "%", 100 * WRONG_MAX, True, f"{wrong:.1%}"),
                     Bar(f"{jitter:.0f} deg: > 6 deg right or asked", 100 * isolated, "%",
                         100 * ISOLATED_MIN if jitter == 7.0 else None, text=f"{isolated:.1%}"),
                     Bar(f"{jitter:.0f} deg: > 6 deg right alone", 100 * alone, "%", text=f"{alone:.1%}"),
                     Bar(f"{jitter:.0f} deg: < 3 deg asked", 100 * close, "%", 100 * CLOSE_ASK_MIN,
                         text=f"{close:.1%}")]
            print(f"{'':>8}wrong {wrong:.1%} (goal <= {WRONG_MAX:.0%}); > 6° right or asked {isolated:.1%}"
                  f"{f' (goal >= {ISOLATED_MIN:.0%})' if jitter == 7.0 else ''}, right alone "
                  f"{alone:.1%}; < 3° asked {close:.1%} (goal >= {CLOSE_ASK_MIN:.0%})")
        print(f"goals: {'met' if ok else 'MISSED'}")
        if groups is not None:
            groups.append(FigureGroup(f"{split}: {SPLITS[split][0]}, seed {seed}, {len(trials)} gestures", bars))
        return ok


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=120)
    ap.add_argument("--split", choices=("dev", "test", "both"), default="both")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the tables' figures into this PNG")
    args = ap.parse_args(argv)
    splits = ("dev", "test") if args.split == "both" else (args.split,)
    groups: list[FigureGroup] = []
    ok = [table(s, args.trials, groups) for s in splits]
    if args.plot:
        drawn = figures("pointing with a human model, by jitter", groups, args.plot, columns=2,
                        subtitle=f"{PEOPLE} people per split; the goals of issue 17")
        print(f"plot: {drawn}")
    return 0 if all(ok) else 1


if __name__ == "__main__":
    sys.exit(main())
