"""A scored GPSR run: commands drawn in an arena's words, each carried out from an episode set
up for it, and scored against what the simulation holds (``virbot gpsr``).

Each episode is the arena laid out with its own seed and the referee's set-up for its
command (:mod:`.staging`), built as a fresh House; the command is said by the user at the
entrance and carried out to the end; the simulation is read at every event (:mod:`.scoring`
never reads the robot's beliefs). Episodes are independent, so the same seed and commands
give the same events and scores.
"""

from __future__ import annotations

import math
import random
import time
import traceback
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..app.house import House
from ..body.robot import measures
from ..core.arena import Arena, read_arena, vocabulary_text
from ..core.cd import parse_all
from ..core.errors import VirbotError
from ..core.events import Event, Source, write_jsonl
from ..core.files import display, read_text
from ..house.arena_scene import Staging, scene_text
from ..house.layout import LAYOUT, Layout, read_layout
from ..house.scene import Scene
from ..house.sim import Sim
from .commands import Item, generate
from .scoring import Check, Ending, Miss, Moment, Score, Truth, score
from .staging import stage

OUTCOMES = ("carried out", "partly", "failed")


@dataclass(frozen=True)
class Episode:
    """One command carried out from its own episode, and how it scored."""

    index: int
    seed: int
    item: Item
    staging: Staging
    score: Score
    sim_s: float
    """Simulated seconds the robot worked."""
    wall_s: float
    events: tuple[Event, ...]

    @property
    def set_up(self) -> bool:
        """Every person and thing the referee pinned is in the episode as pinned."""
        return not self.unset

    unset: tuple[str, ...] = ()
    """What the set-up asked for and the episode does not hold (no room left for it)."""

    @property
    def kind(self) -> str:
        """The command's kind: its first clause's (follow-ups are scored with it)."""
        return self.item.kind.split("+")[0]

    def to_json(self) -> dict[str, object]:
        """The episode as ``virbot gpsr --json`` prints it (schemas/gpsr-episode.schema.json):
        what is the same for the same seed, so no wall-clock time."""
        checks = [{"cd": str(c.cd), "ok": c.ok, **({"miss": c.miss.value} if c.miss else {}),
                   **({"detail": c.detail} if c.detail else {})} for c in self.score.checks]
        return {"index": self.index, "seed": self.seed, "kind": self.item.kind, "command": self.item.command,
                "outcome": self.score.outcome, "checks": checks, "sim_s": round(self.sim_s, 2),
                "unset": list(self.unset)}

    def lines(self) -> list[str]:
        out = [f"{self.index:3d} [{self.item.kind}] {self.item.command}",
               f"    {self.score.outcome} ({self.sim_s:.0f} s simulated, {self.wall_s:.1f} s)"]
        out += [f"    {c.line()}" for c in self.score.checks if not c.ok]
        if self.unset:
            out.append(f"    set-up not held (scored against what the episode holds): {', '.join(self.unset)}")
        return out


@dataclass(frozen=True)
class Trial:
    """A whole run in one arena."""

    arena: str
    seed: int
    episodes: tuple[Episode, ...]

    def by_kind(self) -> dict[str, Counter[str]]:
        out: dict[str, Counter[str]] = {}
        for e in self.episodes:
            out.setdefault(e.kind, Counter())[e.score.outcome] += 1
        return dict(sorted(out.items()))

    @property
    def carried_out(self) -> float:
        return sum(e.score.outcome == "carried out" for e in self.episodes) / max(1, len(self.episodes))

    def table(self) -> list[str]:
        """Per command kind: carried out / partly / failed, then the whole run."""
        out = [f"{'kind':24s} {'n':>4s} {'carried out':>12s} {'partly':>7s} {'failed':>7s}"]
        for kind, c in self.by_kind().items():
            n = sum(c.values())
            out.append(f"{kind:24s} {n:4d} {c['carried out']:5d} ({100 * c['carried out'] / n:3.0f}%) "
                       f"{c['partly']:7d} {c['failed']:7d}")
        total = Counter(e.score.outcome for e in self.episodes)
        out.append(f"{'all':24s} {len(self.episodes):4d} {total['carried out']:5d} ({100 * self.carried_out:3.0f}%) "
                   f"{total['partly']:7d} {total['failed']:7d}")
        return out

    def reasons(self) -> list[str]:
        """Each failure's first miss, counted: what to build next."""
        c = Counter(f"{e.kind}: {m.cd.primitive} {m.miss.value if m.miss else ''}"
                    for e in self.episodes if (m := e.score.first_miss) is not None)
        return [f"{n:4d}  {why}" for why, n in c.most_common()]

    def set_up_line(self) -> str:
        held = [e for e in self.episodes if e.set_up]
        done = sum(e.score.outcome == "carried out" for e in held)
        return (f"set-up held in {len(held)} of {len(self.episodes)} episodes (the others are scored against what "
                f"they hold); of those, {done} carried out")

    def times(self) -> str:
        walls = sorted(e.wall_s for e in self.episodes)
        if not walls:
            return "no episodes"
        p95 = walls[min(len(walls) - 1, math.ceil(0.95 * len(walls)) - 1)]
        return (f"{len(walls)} episodes in {sum(walls):.0f} s: median {walls[len(walls) // 2]:.1f} s, "
                f"p95 {p95:.1f} s per episode")


def read_commands(path: Path, arena: Arena) -> list[Item]:
    """A labelled command file (docs/gpsr.md: each command, its gold CDs indented under it;
    @kind lines name the kind): the gold CDs are what the run scores against."""
    items: list[Item] = []
    kind = "command"
    text: str | None = None
    cds: list[str] = []
    first = 0

    def close() -> None:
        if text is not None:
            if not cds:
                raise VirbotError(f"{text!r} has no gold CDs under it (indent them by four spaces)",
                                  display(path), first)
            items.append(Item(text, tuple(parse_all("\n".join(cds), f"{display(path)}:{first}")), kind))

    for n, line in enumerate(read_text(path).splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if line.startswith("@kind "):
            close()
            text, cds, kind = None, [], line.split(None, 1)[1].strip()
        elif line.startswith("@"):
            continue
        elif line[:1].isspace():
            if text is None:
                raise VirbotError("a gold CD before any command", display(path), n)
            cds.append(line.strip())
        else:
            close()
            text, cds, first = line.strip(), [], n
    close()
    if not items:
        raise VirbotError("no commands in the file", display(path))
    return items


def _truth(scene: Scene, arena: Arena, layout: Layout) -> Truth:
    rooms = {r.name: r.rect for r in layout.rooms}
    stops = {loc.name: (loc.stop if loc.kind != "mark" else loc.at) for loc in layout.locations}
    room_of = {loc.name: loc.room for loc in layout.locations}
    supports = {name: p.support for name, p in scene.objects.items()}
    people = {name: {"NAME": f.name, "POSE": f.pose, "GESTURE": f.gesture, "COLOUR": f.colour,
                     "GARMENT": f.garment, "AT": f.at, "ROOM": f.room} for name, f in scene.people_facts.items()}
    return Truth(arena, rooms, stops, room_of, supports, people, clock=scene.clock, team=dict(scene.robot.team),
                 quiz=dict(scene.quiz), asks={n: p.asks for n, p in scene.people.items() if p.asks})


def _unset(staging: Staging, scene: Scene) -> tuple[str, ...]:
    """The pins the built episode does not hold: a person not there as described, a thing on
    another placement."""
    out = []
    facts = scene.people_facts
    for pin in staging.people:
        fits = [f for f in facts.values() if f.at == pin.location and pin.name in (None, f.name)
                and pin.gesture in (None, f.gesture) and pin.colour in (None, f.colour)
                and pin.garment in (None, f.garment) and pin.pose in (None, f.pose)]
        if not fits:
            out.append(f"{pin.name or 'someone'} at {pin.location}")
    out += [f"{o} on {p}" for o, p in staging.objects if scene.objects[o].support != p]
    return tuple(out)


class _Recorder:
    """Reads the simulation at every event of the episode."""

    def __init__(self, house: House) -> None:
        self.house = house
        self.moments: list[Moment] = []

    def __call__(self, e: Event) -> None:
        sim, scene = self.house.sim, self.house.scene
        xy = (float(sim.robot_pose.p[0]), float(sim.robot_pose.p[1]))
        people = {n: (float(c[0]), float(c[1])) for n, c in sim.people_present().items()}
        said, to = "", ""
        if e.source == Source.SAY:
            said = e.text or " "
            whom = e.cd.get("TO") if e.cd is not None else None
            to = str(whom) if isinstance(whom, str) and whom != "NIL" else ""
        self.moments.append(Moment(e.t, xy, scene.room_at(*xy), sim.robot_holds, people, said, to))

    def ending(self) -> Ending:
        sim, scene = self.house.sim, self.house.scene
        given = dict(sim.given)
        supports = {o: scene.support_at(sim.object_pose(o).p) for o in scene.objects
                    if o not in given and o != sim.robot_holds}
        people = {n: (float(c[0]), float(c[1])) for n, c in sim.people_present().items()}
        return Ending(supports, given, {n: scene.room_at(*xy) for n, xy in people.items()}, people,
                      (float(sim.robot_pose.p[0]), float(sim.robot_pose.p[1])))


Watcher = Callable[[House, Path], tuple[Sim, Callable[[Event], None], Callable[[], None]]]
"""What else watches an episode (``virbot gpsr --mcap``): given its house and folder, the
house's simulation seen through it, a listener for every event, and what finishes it."""


def episode(index: int, item: Item, arena: Arena, layout: Layout, seed: int, work: Path,
            watch: Watcher | None = None) -> Episode:
    """One command from a fresh episode: laid out with ``seed`` and its set-up, carried out,
    scored. The scene and its events are written to ``work``/NNN (``virbot say --scene
    work/NNN`` does it again)."""
    t0 = time.perf_counter()
    staging = stage(item.cds, arena, layout, random.Random(f"gpsr-setup/{seed}"))
    folder = work / f"{index:03d}"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "vocabulary.toml").write_text(vocabulary_text(arena), encoding="utf-8")
    (folder / "scene.toml").write_text(scene_text(layout, arena, seed, staging), encoding="utf-8")
    house = House(str(folder))
    recorder = _Recorder(house)
    sim, heard, done = watch(house, folder) if watch is not None else (None, None, None)

    def on_event(e: Event) -> None:
        recorder(e)
        if heard is not None:
            heard(e)

    try:
        result = house.say(item.command, on_event=on_event, sim=sim)
    except VirbotError:
        raise
    except Exception as e:  # a bug in the robot fails this command, not the whole run  # noqa: BLE001
        where = traceback.extract_tb(e.__traceback__)[-1]
        detail = f"{type(e).__name__}: {e} ({Path(where.filename).name}:{where.lineno})"
        crashed = Score(tuple(Check(cd, False, Miss.CRASHED, detail) for cd in item.cds))
        return Episode(index, seed, item, staging, crashed, house.sim.t, time.perf_counter() - t0, ())
    finally:
        if done is not None:
            done()
    s = score(item.cds, _truth(house.scene, arena, layout), recorder.moments, recorder.ending(), measures(house.scene))
    with open(folder / "events.jsonl", "w", encoding="utf-8") as f:
        write_jsonl(result.events, f)
    return Episode(index, seed, item, staging, s, result.end, time.perf_counter() - t0, result.events,
                   _unset(staging, house.scene))


def run(folder: Path, work: Path, *, layout: Path | None = None, seed: int = 0, count: int = 20,
        commands: Path | None = None, on_episode: Callable[[Episode], None] | None = None,
        watch: Watcher | None = None) -> Trial:
    """``count`` commands (the generator's with ``seed``, or the first of a labelled file),
    each from its own episode (seed ``seed`` + its index)."""
    arena = read_arena(folder)
    hint = layout if layout is not None else folder / LAYOUT
    if not hint.is_file():
        raise VirbotError("no layout hint: pass --layout (docs/arenas.md)", display(hint))
    plan = read_layout(hint, arena)
    items = read_commands(commands, arena)[:count] if commands else generate(arena, seed, count)
    episodes = []
    for i, item in enumerate(items):
        ep = episode(i, item, arena, plan, seed + i, work, watch)
        if on_episode is not None:
            on_episode(ep)
        episodes.append(ep)
    return Trial(arena.folder.name, seed, tuple(episodes))
