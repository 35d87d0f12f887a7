"""The robot's body in the simulation: micro-instructions carried out over simulated time.

A micro-instruction (move to the next place, grasp, open, put down, hand over, look) is
begun, then advanced frame by frame at a realistic pace, so the robot works while the user
goes on. When one ends, the world model is read back from the simulation, not from the plan.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import networkx as nx
import numpy as np

from ..core.beliefs import Beliefs, How
from ..core.cd import CD, Quote
from ..core.events import Event
from ..core.geometry import Point, Pose, min_jerk, yaw_of, yaw_quat
from ..core.vocabulary import Vocabulary
from ..core.world import Appearance, WorldState
from ..house.model import Box3
from ..house.scene import Scene
from ..house.sim import Sim
from ..mind.planner import Execution, Knowledge, Measure, Outcome, Planner, Status
from .eyes import View, in_view, people_in_view, reaches

LOOKS = ("look", "survey")
"""The body's ops that are an ATTEND of the eyes: a look, and a survey (from several standpoints)."""
STOP = "STOP"
"""The CD primitive of "halt", "stop it": a word about the robot's goals, not an act."""
SPEED = 0.6
"""Base speed, metres per second (a service robot indoors)."""
TURN = math.radians(120.0)
"""Turning speed, radians per second."""
REACH = 1.1
"""How far from the base the hand can take something, metres."""
DURATION = {"grasp": 2.0, "place": 2.0, "hand-over": 2.0, "receive": 2.0, "open": 2.5, "close": 2.5, "look": 1.0,
            "survey": 4.0, "hold": 2.0, "let-go": 1.5}
"""Seconds each manipulation takes (a survey: a look from the stop and a step to each side and
back; a look or survey lowered into a cabinet's bottom shelf takes :data:`LOWERING` more)."""
OPEN_SHARE = 0.95
"""The robot opens a door to this share of its widest angle."""
DOOR_OPEN = math.radians(30.0)
"""A door turned further than this is open (to the robot's eyes, and for reaching in)."""
DOOR_BACK_OFF = 0.9
"""How far the base backs off while it pulls a door open (metres): the cupboard's door of
0.8 m hit its arm at 30 degrees from its stop, and at 52 degrees after backing off 0.5 m."""
PUSH_GAP = 0.05
"""How far in front of the base's rim a furniture item it pushes stands, metres."""
FREE_SPACE = 0.15
"""How far (metres, between centres) a thing put down keeps from the things already there."""
FOLLOW_GAP = 1.0
"""How far behind the robot a person it guides walks, metres."""
FOLLOW_BEHIND = 1.0
"""How far behind a person it follows the robot keeps, metres along their way."""
FOLLOW_SPEED = 1.2
"""The base's top speed when it follows someone, metres per second: a person walks faster
than the robot's own pace (:data:`SPEED`), and a base that keeps up must too."""
LEAD_WAIT = 1.4
"""A person followed who is this far ahead along their way (metres) waits for the robot, as
someone leading does when they look back."""
CRUMB = 0.05
"""How far apart the footsteps the robot follows are, metres."""
USER_STILL_S = 2.0
"""The VR user the robot follows has stopped once they have stood this long within
:data:`USER_STEP` of one spot (they walk as their trajectory says, not as the robot asks)."""
USER_STEP = 0.25
"""Metres: a tracked head that moves less than this is someone standing (sway, a look round)."""
FOLLOW_USER_S = 600.0
"""The longest the robot follows the VR user, seconds: they may walk the whole house."""
BODY_RADIUS = 0.35
"""Half the robot base's width plus a margin, metres."""
SWEEP = (math.radians(-25.0), 0.0, math.radians(25.0))
"""A look at a place sweeps the head across it, radians from facing it: a long sideboard is
wider than the camera sees from its stop."""
SIDESTEP = 0.5
"""A survey of a place (a count must miss nothing) also looks from this far to each side of
its stop, metres along the furniture's front (less on a narrow one): past a ketchup bottle
hiding a knife, or the arm of someone sitting on the sofa."""
LOWERED = 0.25
"""A look at a cabinet whose bottom shelf the head cannot see (the board above hides it) also
looks with the camera lowered to this height above that compartment's middle, metres."""
LOWERING = 1.0
"""Seconds a lowered look adds (the torso down and up again)."""
PAN_GLANCE = math.radians(20.0)
"""A look round a room (ATTEND to the room) turns a full circle, the camera glancing after
each turn of this much: what and whom it sees on the way are its beliefs."""
RAY_HEIGHTS = (0.06, 0.22)
"""Heights of the rays that check a leg is free (below table tops, above the floor), metres."""


class FloorMap:
    """Where the base can go: an occupancy grid of the house (walls and furniture grown by
    the robot's size), searched when the straight leg between two places is blocked: the
    finer path inside the rooms that the place graph leaves out."""

    CELL = 0.1
    """Grid cell, metres."""
    MARGIN = 0.8 * 0.35
    """How far the base's centre keeps from an obstacle, metres."""

    def __init__(self, scene: Scene) -> None:
        w, d = scene.size
        self.shape = (int(math.ceil(w / self.CELL)) + 1, int(math.ceil(d / self.CELL)) + 1)
        self.static = np.zeros(self.shape, dtype=bool)
        t = scene.wall_thickness / 2
        for wall in scene.walls:
            for x0, y0, x1, y1 in wall.pieces():
                self._fill(self.static, min(x0, x1) - t, min(y0, y1) - t, max(x0, x1) + t, max(y0, y1) + t)
        for box in scene.boxes.values():
            self._fill(self.static, box.lo[0], box.lo[1], box.hi[0], box.hi[1])
        self.graph = nx.grid_2d_graph(*self.shape)

    def _fill(self, grid: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> None:
        """Mark the cells whose centre lies within the box grown by :data:`MARGIN` (not every
        cell it touches: the 0.65 m between the dining table and the wall must stay open)."""
        m, c = self.MARGIN, self.CELL
        i0, j0 = math.ceil((x0 - m) / c - 1e-9), math.ceil((y0 - m) / c - 1e-9)
        i1, j1 = math.floor((x1 + m) / c + 1e-9), math.floor((y1 + m) / c + 1e-9)
        grid[max(i0, 0):max(i1 + 1, 0), max(j0, 0):max(j1 + 1, 0)] = True

    def _occupied(self, obstacles: Sequence[tuple[float, float, float, float]]) -> np.ndarray:
        """The grid with the obstacles (x0, y0, x1, y1) grown into it too."""
        occupied = self.static.copy()
        for box in obstacles:
            self._fill(occupied, *box)
        return occupied

    def cell(self, xy: Point) -> tuple[int, int]:
        return (min(max(int(round(xy[0] / self.CELL)), 0), self.shape[0] - 1),
                min(max(int(round(xy[1] / self.CELL)), 0), self.shape[1] - 1))

    def path(self, a: Point, b: Point,
             obstacles: Sequence[tuple[float, float, float, float]]) -> list[tuple[float, float]] | None:
        """Waypoints from a to b around the obstacles (x0, y0, x1, y1), or None."""
        occupied = self._occupied(obstacles)
        start, goal = self.cell(a), self.cell(b)
        for c in (start, goal):  # the base stands there already, or will: near furniture
            occupied[max(c[0] - 2, 0):c[0] + 3, max(c[1] - 2, 0):c[1] + 3] = False

        def cost(u: tuple[int, int], v: tuple[int, int], _: dict) -> float | None:
            return None if occupied[v] else 1.0

        try:
            cells = nx.astar_path(self.graph, start, goal, heuristic=lambda u, v: math.dist(u, v), weight=cost)
        except nx.NetworkXNoPath:
            return None
        points = [(i * self.CELL, j * self.CELL) for i, j in cells]
        points[0], points[-1] = (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))
        return self._shortcut(points, occupied)

    def near(self, target: Point, within: float, start: Point,
             obstacles: Sequence[tuple[float, float, float, float]]) -> tuple[float, float] | None:
        """The free spot for the base within ``within`` of ``target`` nearest ``start`` (the
        other side of a table, when the thing lies beyond the arm's reach from its stop)."""
        ii, jj = np.nonzero(~self._occupied(obstacles))
        xy = np.stack([ii, jj], axis=1) * self.CELL
        ok = np.linalg.norm(xy - np.asarray(target[:2]), axis=1) <= within
        if not ok.any():
            return None
        best = xy[ok][int(np.argmin(np.linalg.norm(xy[ok] - np.asarray(start[:2]), axis=1)))]
        return float(best[0]), float(best[1])

    def walk(self, points: Sequence[Point]) -> list[tuple[float, float]]:
        """A person's walk through ``points`` (their place graph path), the points after the
        first: each leg that walls or furniture stand across goes round them, and a turn a
        straight free line can skip is skipped (from one door to the next across a room, not
        by its middle)."""
        xy = [(float(p[0]), float(p[1])) for p in points]
        out = xy[:1]
        for a, b in zip(xy, xy[1:]):
            out += [b] if self._clear(a, b, self.static) else self.path(a, b, ()) or [b]
        return self._shortcut(out, self.static)

    def clear(self, a: Point, b: Point, start: float = 0.3) -> bool:
        """Whether the straight line from a to b keeps off walls and furniture, but for its
        first ``start`` metres (a base at a furniture's stop stands close to it already)."""
        return self._clear(a, b, self.static, start)

    def _shortcut(self, points: list[tuple[float, float]], occupied: np.ndarray) -> list[tuple[float, float]]:
        """Drop the waypoints a straight free line can skip."""
        out = [points[0]]
        i = 0
        while i < len(points) - 1:
            j = len(points) - 1
            while j > i + 1 and not self._clear(points[i], points[j], occupied):
                j -= 1
            out.append(points[j])
            i = j
        return out[1:]

    def _clear(self, p: Point, q: Point, occupied: np.ndarray, start: float = 0.0) -> bool:
        """No occupied cell on the line from p to q (points every half cell), but for its
        first ``start`` metres."""
        n = max(2, int(math.dist(p, q) / (self.CELL / 2)))
        steps = ((p[0] + (q[0] - p[0]) * k / n, p[1] + (q[1] - p[1]) * k / n) for k in range(1, n))
        return not any(occupied[self.cell(c)] for c in steps if start < math.dist(c, p))


@dataclass
class _Doing:
    op: str
    obj: str
    from_: str
    to: str
    elapsed: float = 0.0
    waypoints: list[tuple[float, float]] = field(default_factory=list)
    note: str = ""
    start: tuple[float, float] = (0.0, 0.0)
    """Where the base stood when the instruction began."""
    turned: float = 0.0
    """How far a look round a room has turned, radians."""
    walk: list[tuple[float, float]] = field(default_factory=list)
    """The way still ahead of the person the robot follows (floor points)."""
    trail: list[tuple[float, float]] = field(default_factory=list)
    """Their footsteps the robot has not yet reached, every :data:`CRUMB` metres."""
    limit: float = 0.0
    """Seconds a follow may take before the robot gives them up as lost."""
    anchor: tuple[float, float] = (0.0, 0.0)
    """Where the followed VR user last stood still."""
    still: float = 0.0
    """Seconds they have stood within :data:`USER_STEP` of ``anchor``."""
    low: float | None = None
    """A look's lowered camera height (:meth:`SimBody.low_look`), if it needs one."""


class SimBody:
    """The robot as the planner drives it, inside one :class:`Sim`."""

    def __init__(self, sim: Sim, people: dict[str, str] | None = None, floor: FloorMap | None = None) -> None:
        """``floor``: the scene's grid, built once by its owner (a House) since the walls and
        furniture do not move; built here when not given."""
        self.sim = sim
        self.scene: Scene = sim.scene
        self.place = sim.scene.start["robot"].at
        """The place node the robot last reached."""
        self.people = dict(people or {n: s.at for n, s in sim.scene.start.items() if n != "robot"})
        """Person -> the place node where they are (the user's is kept up to date by the replay)."""
        self.doing: _Doing | None = None
        self.floor = floor if floor is not None else FloorMap(sim.scene)
        self.view = View.of(sim.scene)
        self._cabinets = frozenset(n for n, f in sim.scene.furniture.items() if f.kind.door is not None)
        self.beliefs = Beliefs()
        """What the robot believes; :meth:`world` brings it up to date."""
        self.leading: str | None = None
        """The person walking behind the robot (guided), if any."""
        self.pushing: tuple[str, Pose] | None = None
        """The movable furniture item the robot holds and pushes, and its pose in the base's frame."""

    # -- what the simulation shows
    def truth(self) -> dict[str, str]:
        """Where everything really is: each object's furniture or holder, the robot's and
        each person's place node. What a scorer reads; the robot reads its beliefs."""
        at, _ = self._truth()
        return {**at, "robot": self.place, **self.people}

    def _truth(self) -> tuple[dict[str, str], frozenset[str]]:
        """Where everything really is in the simulation, and which doors are open."""
        sim, scene = self.sim, self.scene
        held_by_user = {g.obj: sim.user for g in sim.grips.values() if g.obj}
        at: dict[str, str] = {}
        for name in scene.objects:
            if name == sim.robot_holds:
                at[name] = "robot"
            elif name in sim.given:
                at[name] = sim.given[name]
            elif name in held_by_user:
                at[name] = held_by_user[name]
            else:
                at[name] = scene.support_at(sim.object_pose(name).p)
        opened = frozenset(n for n, a in sim.door_angles().items() if a > DOOR_OPEN)
        return at, opened

    def world(self) -> WorldState:
        """The robot's world model: its beliefs (what its camera saw, when; what it did
        itself; what the VR system saw the user do), brought up to date with what the camera
        sees now. It starts knowing only what it sees from where it stands."""
        self.beliefs = self._glance(self.beliefs)
        return self.beliefs.world(self.scene.room_of, {"robot": self.place, **self.people}, self.scene.objects,
                                  self._cabinets)

    def _glance(self, b: Beliefs) -> Beliefs:
        """``b`` with what the robot sees now and what it did since."""
        sim, t = self.sim, self.sim.t
        truth, opened = self._truth()
        cabinets = self._cabinets
        for name, place in truth.items():
            if place == "robot" or (name in sim.given and place == sim.given[name]):
                b = b.saw(name, place, t, How.DONE)
            elif b.where(name) == "robot":  # put down: it knows where
                b = b.saw(name, place, t, How.DONE)
        for name, place in in_view(sim, self.view, truth, frozenset(cabinets - opened)).items():
            b = b.saw(name, place, t)
        for person in people_in_view(sim, self.view):
            b = b.looked(person, self.appearance(person), t)
        here = self.scene.room_at(*sim.robot_pose.p[:2])
        for cabinet in sorted(cabinets):
            if self.scene.furniture[cabinet].room == here:
                b = b.door(cabinet, cabinet in opened, t)
        return b

    def appearance(self, person: str) -> Appearance:
        """How a person looks in the simulation (as the scene poses and dresses them): what
        the camera reads off their figure when it sees them."""
        st, p = self.scene.start[person], self.scene.people[person]
        clothing = p.clothing
        return Appearance(st.pose or ("sitting" if st.seated else "standing"), st.gesture,
                          clothing.colour if clothing else "", clothing.garment if clothing else "")

    def looked_at(self, place: str, around: bool = False, low: float | None = None) -> None:
        """An ATTEND at ``place`` ended: the head swept across it (:data:`SWEEP`), with the
        camera lowered to ``low`` too (:meth:`low_look`), and, with ``around`` (a survey),
        from each side (:meth:`_vantages`); what was believed there and not seen is not there
        (its place is unknown again)."""
        truth, opened = self._truth()
        hidden = frozenset(n for n, f in self.scene.furniture.items() if f.kind.door is not None) - opened
        xy, yaw = np.array(self.sim.robot_pose.p[:2]), self._yaw()
        views = [(xy, yaw, self.view), *(self._vantages(place, xy) if around else [])]
        if low is not None:
            views.append((xy, yaw, replace(self.view, position=(*self.view.position[:2], low))))
        seen: dict[str, str] = {}
        for at, facing, view in views:
            for turn in SWEEP:
                self._set(at, facing + turn)
                seen.update(in_view(self.sim, view, truth, hidden))
        self._set(xy, yaw)
        for name, where in sorted(seen.items()):
            self.beliefs = self.beliefs.saw(name, where, self.sim.t)
        if place in hidden:
            return
        for name, s in sorted(self.beliefs.at.items()):
            if s.place == place and name not in seen:
                self.beliefs = self.beliefs.forget(name)

    def low_look(self, place: str) -> float | None:
        """The camera's height for a look into a cabinet's compartment whose floor it cannot
        see from where the base stands, facing it (the board above hides the bottom shelf of
        a bookcase from a head at 1.3 m): the lowest such compartment's middle plus
        :data:`LOWERED`; None when it sees every one, the place is no cabinet with shelves, or
        its door is shut (nothing inside is seen)."""
        f = self.scene.furniture.get(place)
        shut = f is not None and f.kind.door is not None and self.sim.door_angles()[place] < DOOR_OPEN
        if f is None or len(f.kind.shelves) < 2 or shut:
            return None
        here = np.array(self.sim.robot_pose.p[:2])
        towards = np.array(f.pose.p[:2]) - here
        towards /= max(float(np.linalg.norm(towards)), 1e-9)
        eye = np.array([*(here + towards * self.view.position[0]), self.view.position[2]])
        w = f.kind.size[0]
        tops = (*f.kind.shelves[1:], f.kind.size[2])
        for floor, top in zip(f.kind.shelves, tops):
            if top < eye[2] and not any(reaches(self.sim, eye, np.asarray(f.pose.transform((x, 0.0, floor + 0.02))))
                                         for x in (-w / 4, 0.0, w / 4)):
                return (floor + top) / 2 + LOWERED
        return None

    def _vantages(self, place: str, here: np.ndarray) -> list[tuple[np.ndarray, float, View]]:
        """Where else a survey of a furniture item looks from, each (floor point, yaw, camera):
        :data:`SIDESTEP` to either side along its front, where the base can step clear of walls,
        furniture and people."""
        f = self.scene.furniture.get(place)
        if f is None:
            return []
        centre = np.array(f.pose.p[:2])
        towards = centre - here
        towards /= max(float(np.linalg.norm(towards)), 1e-9)
        side = np.array([-towards[1], towards[0]])
        axis = np.array(f.pose.rotate((1.0, 0.0, 0.0))[:2])
        w, dpt = f.kind.size[:2]
        reach = min(SIDESTEP, abs(w / 2 * float(axis @ side)) + abs(dpt / 2 * float(axis @ towards)))
        out = []
        for sign in (-1.0, 1.0):
            at = here + sign * reach * side
            free = not self.floor.static[self.floor.cell(tuple(at))] and self.floor.clear(tuple(here), tuple(at), 0.0)
            if free and not self._blocked(here, at, {place}):
                out.append((at, math.atan2(centre[1] - at[1], centre[0] - at[0]), self.view))
        return out

    def notice(self, thing: str) -> None:
        """The VR system saw the user act on ``thing``: the model learns where it is now."""
        truth, _ = self._truth()
        if thing in truth:
            self.beliefs = self.beliefs.saw(thing, truth[thing], self.sim.t, How.PERCEIVED)

    # -- doing things
    def halt(self) -> None:
        """Stop now: the base stands where it is, at the place node nearest it in its room; a
        person it guided or followed stops too, known at the node nearest them."""
        d, self.doing = self.doing, None
        for person in {self.leading, d.obj if d is not None and d.op == "follow" else None} - {None, self.sim.user}:
            assert person is not None
            self.people[person] = self._nearest_node(self.sim.person_pose(person).p[:2])
        self.leading = None
        if self.pushing is not None:  # what it pushed stays where it is now
            self._let_go()
        self.place = self._nearest_node(self.sim.robot_pose.p[:2])

    def _nearest_node(self, xy: Point) -> str:
        """The place node nearest a floor point, in its room (any, outside the rooms)."""
        room = self.scene.room_at(float(xy[0]), float(xy[1]))
        nodes = [p for p in self.scene.places.values() if p.room == room] or list(self.scene.places.values())
        return min(nodes, key=lambda p: (math.dist(p.xy, xy[:2]), p.name)).name

    def begin(self, op: str, obj: str, from_: str, to: str) -> Outcome | None:
        """Start a micro-instruction; an Outcome at once when it cannot even start."""
        self.doing = _Doing(op, obj, from_, to, start=tuple(self.sim.robot_pose.p[:2]))  # type: ignore[arg-type]
        if op == "move":
            if to not in self.scene.places:
                return self._end(Status.UNKNOWN_PLACE)
            a = np.array(self.sim.robot_pose.p[:2])
            b = np.array(self.scene.places[to].xy)
            self.doing.waypoints = [tuple(b)]
            ends = (self.scene.places[to], self.scene.places.get(self.place))
            if self._blocked(a, b, {p.stop for p in ends if p is not None and p.stop}):
                detour = self.floor.path(a, b, self._floor_obstacles())
                if detour is None:
                    return self._end(Status.BLOCKED)
                self.doing.waypoints = detour
                self.doing.note = f"around an obstacle ({len(detour) - 1} waypoints)"
        if op == "grasp" and obj in self.scene.objects:
            self._approach(self.doing)
        if op in LOOKS:
            self.doing.low = self.low_look(to)
        if op == "follow":
            return self._start_follow(self.doing)
        if op == "listen":  # the person says their quiz question when the robot asks for it
            person = self.scene.people.get(obj)
            return self._end(Status.OK, person.asks if person is not None else "")
        return None

    def destination(self, person: str) -> str:
        """Where a person goes when they lead the robot and the command names no place: the
        room after theirs in the scene's list of rooms (after the last, the first). A fixed
        rule, so an episode's walk is the same every time."""
        rooms = [r.name for r in self.scene.rooms]
        here = self.scene.room_of.get(self.people[person], rooms[0])
        return rooms[(rooms.index(here) + 1) % len(rooms)] if here in rooms else rooms[0]

    def _start_follow(self, d: _Doing) -> Outcome | None:
        """The person to follow sets off: their way along the place graph (round walls
        through doors, round furniture) from where their figure stands to their destination."""
        if d.obj == self.sim.user:
            return self._start_following_user(d)
        if d.obj not in self.people or self.people[d.obj] not in self.scene.places:
            return self._end(Status.NOBODY)
        d.to = d.to if d.to in self.scene.places else self.destination(d.obj)
        nodes = nx.dijkstra_path(self.scene.graph, self.people[d.obj], d.to, weight="length")
        here = tuple(self.sim.person_pose(d.obj).p[:2])
        d.walk = self.floor.walk([here, *(self.scene.places[n].xy for n in nodes)])
        d.trail = [(float(here[0]), float(here[1]))]
        metres = sum(math.dist(a, b) for a, b in zip([here, *d.walk], d.walk))
        d.limit = 30.0 + 3.0 * metres / min(self.scene.people[d.obj].speed, FOLLOW_SPEED)
        return None

    def _start_following_user(self, d: _Doing) -> Outcome | None:
        """The VR user walks as their trajectory says, not as the robot asks: the base sets
        off along the place graph to where they stand now (they may have walked on while it
        came to them), then along their footsteps as they make them."""
        here, user = tuple(self.sim.robot_pose.p[:2]), self.sim.user_xy()
        nodes = nx.dijkstra_path(self.scene.graph, self._nearest_node(here), self._nearest_node(user),
                                 weight="length")
        d.trail = self.floor.walk([here, *(self.scene.places[n].xy for n in nodes), user])
        d.anchor, d.limit, d.to = user, FOLLOW_USER_S, ""
        return None

    def _follow_user(self, d: _Doing, dt: float) -> Outcome | None:
        """One frame of following the VR user: their footsteps as the tracker gives them, the
        base behind them along those; done once they have stood still a while, the robot
        just behind."""
        person = np.array(self.sim.user_xy())
        if math.dist(d.trail[-1], person) >= CRUMB:
            d.trail.append((float(person[0]), float(person[1])))
        if math.dist(d.anchor, person) > USER_STEP:
            d.anchor, d.still = (float(person[0]), float(person[1])), 0.0
        else:
            d.still += dt
        behind = self._drive_behind(d, person, dt)
        if d.still >= USER_STILL_S and behind <= FOLLOW_BEHIND + 0.3:
            self.place = self._nearest_node(self.sim.robot_pose.p[:2])
            return self._end(Status.OK)
        if d.elapsed > d.limit:
            return self._end(Status.LOST)
        return None

    def _approach(self, d: _Doing) -> None:
        """A thing beyond the arm's reach from the stop (the far side of the kitchen table):
        the base goes round to the nearest spot within reach first, if the floor has one."""
        here = np.array(self.sim.robot_pose.p[:2])
        thing = np.array(self.sim.object_pose(d.obj).p[:2])
        if float(np.linalg.norm(thing - here)) <= REACH:
            return
        obstacles = self._floor_obstacles()
        spot = self.floor.near(thing, REACH - 0.15, here, obstacles)
        path = None if spot is None else self.floor.path(here, spot, obstacles)
        if path:
            d.waypoints, d.note = path, f"round to the {d.obj}'s side"

    def update(self, dt: float) -> Outcome | None:
        """Advance the current micro-instruction by ``dt`` seconds; its Outcome when it ends."""
        d = self.doing
        if d is None:
            return None
        d.elapsed += dt
        if d.op == "move":
            return self._drive(d, dt)
        if d.op == "follow":
            return self._follow_user(d, dt) if d.obj == self.sim.user else self._follow(d, dt)
        if d.waypoints:  # going round to the thing first; the grasp's own time starts there
            self._drive(d, dt)
            d.elapsed = 0.0
            return None
        if d.op in LOOKS and d.to in self.scene.room_of and self.scene.room_of[d.to] == d.to:
            if d.turned < 2 * math.pi:  # round the room, glancing as it turns
                step = min(TURN * dt, 2 * math.pi - d.turned)
                before = int(d.turned / PAN_GLANCE)
                self._set(np.array(self.sim.robot_pose.p[:2]), self._yaw() + step)
                d.turned += step
                if int(d.turned / PAN_GLANCE) > before or d.turned >= 2 * math.pi:
                    self.beliefs = self._glance(self.beliefs)
                d.elapsed = 0.0
                return None
        elif d.op in LOOKS:
            target = self._point_of(d.to)
            if target is not None and not self._turn_towards(target, dt):
                d.elapsed = 0.0  # still turning: the look's own second starts once it faces the target
                return None
        if d.elapsed < DURATION.get(d.op, 1.0) + (LOWERING if d.low is not None else 0.0):
            if d.op in ("open", "close"):  # the door swings over where it stands: it backs off
                share = d.elapsed / DURATION[d.op]
                swung = min(1.0, share / 0.55)
                self.sim.set_door(d.obj, self._open_angle(d.obj) * (swung if d.op == "open" else 1.0 - swung))
                self._step_back_from(d, share)
            return None
        return self._finish(d)

    def _finish(self, d: _Doing) -> Outcome:
        sim = self.sim
        if d.op == "grasp":
            if (self.scene.support_at(sim.object_pose(d.obj).p) != d.from_ and d.obj not in sim.given) \
                    or not sim.robot_take(d.obj, REACH):
                if self.beliefs.where(d.obj) == d.from_:  # the hand found nothing there
                    self.beliefs = self.beliefs.forget(d.obj)
                return self._end(Status.NOT_THERE)
            return self._end(Status.OK)
        if d.op in LOOKS:
            self.looked_at(d.to, around=d.op == "survey", low=d.low)
        if d.op == "open":
            sim.set_door(d.obj, self._open_angle(d.obj))
            self._step_back_from(d, 1.0)
            if sim.door_angles()[d.obj] < DOOR_OPEN:
                return self._end(Status.STUCK)
            return self._end(Status.OK)
        if d.op == "hold":
            return self._end(self._hold(d.obj))
        if d.op == "let-go" and self.pushing is not None:
            self._let_go()
            return self._end(Status.OK)
        if d.op in ("lead", "release"):  # the guided person walks behind from now on, or stops
            self.leading = d.obj if d.op == "lead" and d.obj in self.people else None
            return self._end(Status.OK if d.op == "release" or self.leading else Status.NOBODY)
        if d.op == "close":
            sim.set_door(d.obj, 0.0)
            self._step_back_from(d, 1.0)
            if sim.door_angles()[d.obj] > DOOR_OPEN:
                return self._end(Status.STUCK)
            return self._end(Status.OK)
        if d.op == "place":
            if not sim.robot_holds:
                return self._end(Status.EMPTY_HAND)
            sim.robot_release(self._surface_point(d.to))
            return self._end(Status.OK)
        if d.op == "receive":
            if sim.robot_holds or not sim.robot_take_from(d.obj, d.from_):
                return self._end(Status.NOBODY)
            return self._end(Status.OK)
        if d.op == "hand-over":
            if d.to not in self.people or not sim.robot_holds:
                return self._end(Status.NOBODY)
            sim.robot_give(d.to, self._hands_of(d.to))
            return self._end(Status.OK)
        return self._end(Status.OK)

    def _end(self, status: Status, detail: str = "") -> Outcome:
        self.doing = None
        return Outcome(status, self.sim.t, detail)

    def _floor_obstacles(self) -> list[tuple[float, float, float, float]]:
        """Footprints of the free objects lying on the floor (fallen or left there)."""
        out = []
        rooms = {r.name for r in self.scene.rooms}
        for name, placed in self.scene.objects.items():
            p = self.sim.object_pose(name).p
            if name != self.sim.robot_holds and self.scene.support_at(p) in rooms:
                r = max(placed.kind.size[:2]) / 2
                out.append((p[0] - r, p[1] - r, p[0] + r, p[1] + r))
        return out

    # -- motion
    def _drive(self, d: _Doing, dt: float) -> Outcome | None:
        goal = np.array(d.waypoints[0])
        pose = self.sim.robot_pose
        here = np.array(pose.p[:2])
        delta = goal - here
        dist = float(np.linalg.norm(delta))
        if dist < 1e-3:
            d.waypoints.pop(0)
            if d.waypoints or d.op != "move":
                return None
            self.place = d.to
            if self.leading:  # tracked where the robot brought them
                self.people[self.leading] = d.to
            return self._end(Status.OK, d.note)
        heading = math.atan2(delta[1], delta[0])
        yaw = self._yaw()
        turn = (heading - yaw + math.pi) % (2 * math.pi) - math.pi
        if abs(turn) > math.radians(5):
            self._set(here, yaw + math.copysign(min(abs(turn), TURN * dt), turn))
            return None
        step = min(dist, SPEED * dt)
        ahead = here + delta / dist * step
        self._set(ahead, heading)
        if self.leading:
            behind = ahead - FOLLOW_GAP * np.array([math.cos(heading), math.sin(heading)])
            self.sim.move_person(self.leading, float(behind[0]), float(behind[1]), heading)
        return None

    def _follow(self, d: _Doing, dt: float) -> Outcome | None:
        """One frame of following a simulated person: they walk on at their speed (waiting
        while the robot is more than :data:`LEAD_WAIT` behind), the base behind them."""
        person = np.array(self.sim.person_pose(d.obj).p[:2])
        here = np.array(self.sim.robot_pose.p[:2])
        behind = self._behind(d, here, person)
        if d.walk and behind <= LEAD_WAIT:
            step = self.scene.people[d.obj].speed * dt
            while step > 1e-9 and d.walk:
                goal = np.array(d.walk[0])
                left = float(np.linalg.norm(goal - person))
                if left <= step:
                    d.walk.pop(0)
                if left > 1e-9:
                    heading = math.atan2(goal[1] - person[1], goal[0] - person[0])
                    person = goal if left <= step else person + (goal - person) / left * step
                    self.sim.move_person(d.obj, float(person[0]), float(person[1]), heading)
                step -= min(left, step)
            if math.dist(d.trail[-1], person) >= CRUMB:
                d.trail.append((float(person[0]), float(person[1])))
        behind = self._drive_behind(d, person, dt)
        if not d.walk and behind <= FOLLOW_BEHIND + 0.05:
            self.people[d.obj] = self.place = d.to  # they stopped there, the robot just behind
            return self._end(Status.OK)
        if d.elapsed > d.limit:
            return self._end(Status.LOST)
        return None

    def _drive_behind(self, d: _Doing, person: np.ndarray, dt: float) -> float:
        """The base drives along the footsteps, cutting a corner only where the straight line
        keeps off walls and furniture, until it is :data:`FOLLOW_BEHIND` behind the person,
        and turns to keep them in view; how far behind them it is then."""
        here = np.array(self.sim.robot_pose.p[:2])
        # the farthest footstep the base can drive straight to
        carrot = next((i for i in range(len(d.trail) - 1, 0, -1) if self.floor.clear(here, d.trail[i])), 0)
        del d.trail[:carrot]
        target = np.array(d.trail[0])
        behind = self._behind(d, here, person)
        gap = float(np.linalg.norm(target - here))
        if behind > FOLLOW_BEHIND and gap > 1e-6:
            here = here + (target - here) / gap * min(FOLLOW_SPEED * dt, gap, behind - FOLLOW_BEHIND)
        heading = math.atan2(person[1] - here[1], person[0] - here[0])
        turn = (heading - self._yaw() + math.pi) % (2 * math.pi) - math.pi
        self._set(here, self._yaw() + math.copysign(min(abs(turn), TURN * dt), turn))
        return self._behind(d, here, person)

    @staticmethod
    def _behind(d: _Doing, here: np.ndarray, person: np.ndarray) -> float:
        """How far the robot is behind the person along their footsteps, metres."""
        steps = [tuple(here), *d.trail, tuple(person)]
        return float(sum(math.dist(a, b) for a, b in zip(steps, steps[1:])))

    def _open_angle(self, cabinet: str) -> float:
        """Nearly as far as the door goes: a door opened less stands in front of the shelves."""
        door = self.scene.furniture[cabinet].kind.door
        assert door is not None
        return OPEN_SHARE * door.max_angle

    def _step_back_from(self, d: _Doing, share: float) -> None:
        """A door swings out over where the robot stands: it backs off while it pulls (over
        the first 40% of the time; the door is fully open at 55%) and steps in again over the
        last 30%."""
        cabinet = np.array(self.scene.furniture[d.obj].pose.p[:2])
        start = np.array(d.start)
        away = start - cabinet
        away /= max(float(np.linalg.norm(away)), 1e-9)
        out = min(1.0, share / 0.4) if share < 0.7 else max(0.0, (1.0 - share) / 0.3)
        self._set(start + away * DOOR_BACK_OFF * min_jerk(out), self._yaw())

    def _yaw(self) -> float:
        return yaw_of(self.sim.robot_pose.q)

    def _set(self, xy: np.ndarray, yaw: float) -> None:
        """Put the base there, and the furniture it pushes in front of it."""
        self.sim.set_robot(float(xy[0]), float(xy[1]), yaw)
        if self.pushing is not None:
            name, offset = self.pushing
            self.sim.move_furniture(name, self.sim.robot_pose * offset)

    def _hold(self, name: str) -> Status:
        """Take hold of a movable furniture item within reach, to push it: it comes to stand
        just in front of the base (:data:`PUSH_GAP`), turned as it was to the robot."""
        if name not in self.sim.moving:
            return Status.NOT_THERE
        base, pose = self.sim.robot_pose, self.sim.furniture_pose(name)
        local = base.inverse() * pose
        if math.dist(base.p[:2], pose.p[:2]) > REACH + max(self.scene.furniture[name].kind.size[:2]):
            return Status.NOT_THERE
        turned = yaw_of(local.q)
        w, dpt = self.scene.furniture[name].kind.size[:2]
        half = abs(w / 2 * math.sin(turned)) + abs(dpt / 2 * math.cos(turned))
        self.pushing = (name, Pose.of((BODY_RADIUS + PUSH_GAP + half, 0.0, 0.0), yaw_quat(turned)))
        self._set(np.array(base.p[:2]), self._yaw())
        return Status.OK

    def _let_go(self) -> None:
        """Leave the furniture it pushes where it stands: the model has it in that room."""
        assert self.pushing is not None
        name, self.pushing = self.pushing[0], None
        xy = self.sim.furniture_pose(name).p[:2]
        self.beliefs = self.beliefs.saw(name, self.scene.room_at(float(xy[0]), float(xy[1])), self.sim.t, How.DONE)

    def _turn_towards(self, target: np.ndarray, dt: float) -> bool:
        """One frame's turn towards ``target``; whether the robot faced it already."""
        here = np.array(self.sim.robot_pose.p[:2])
        heading = math.atan2(target[1] - here[1], target[0] - here[0])
        yaw = self._yaw()
        turn = (heading - yaw + math.pi) % (2 * math.pi) - math.pi
        self._set(here, yaw + math.copysign(min(abs(turn), TURN * dt), turn))
        return abs(turn) < math.radians(2.0)

    def _blocked(self, a: np.ndarray, b: np.ndarray, serves: set[str]) -> bool:
        """Something stands in the base's way along the straight leg from a to b: rays from
        the rim of the base, at its middle and both sides, low and at knee height. The
        furniture the robot goes up to, or stands at (the stops of both ends), does not count."""
        length = float(np.linalg.norm(b - a))
        if length <= BODY_RADIUS:
            return False
        unit = (b - a) / length
        side = np.array([-unit[1], unit[0]])
        ignore = serves | {"robot"} | ({self.pushing[0]} if self.pushing else set())
        for offset in (0.0, -0.8 * BODY_RADIUS, 0.8 * BODY_RADIUS):
            start = a + unit * BODY_RADIUS + side * offset
            for height in RAY_HEIGHTS:
                hit = self.sim.raycast((start[0], start[1], height), (unit[0], unit[1], 0.0), length - BODY_RADIUS)
                if hit is not None and hit.thing not in ignore and not hit.thing.startswith("user"):
                    return True
        return False

    # -- where things are
    def _point_of(self, name: str) -> np.ndarray | None:
        """Where to look for ``name``: a furniture item itself (not its stop, where the robot
        stands), a room's or door's node, a person's place."""
        if name in self.scene.furniture:
            return np.array(self.scene.furniture[name].pose.p[:2])
        if name in self.scene.places:
            return np.array(self.scene.places[name].xy)
        if name in self.people and self.people[name] in self.scene.places:
            return np.array(self.scene.places[self.people[name]].xy)
        return None

    def _free_spot(self, box: Box3, preferred: np.ndarray) -> np.ndarray:
        """``preferred`` if no other thing stands within ``FREE_SPACE`` of it, else the free
        spot over ``box`` within the arm's reach nearest it (a glass put down where the plate
        stands knocks the plate off); ``preferred`` when the box is full."""
        lo, hi = np.array(box.lo), np.array(box.hi)
        others = np.array([p[:2] for p in (self.sim.object_pose(n).p for n in self.scene.objects
                                           if n != self.sim.robot_holds)
                           if np.all(p[:2] > lo[:2] - 0.1) and np.all(p[:2] < hi[:2] + 0.1)
                           and lo[2] - 0.1 < p[2] < hi[2] + 0.5]).reshape(-1, 2)
        if not len(others) or np.min(np.linalg.norm(others - preferred, axis=1)) >= FREE_SPACE:
            return preferred
        grid = np.array([(x, y) for x in np.arange(lo[0] + 0.08, hi[0] - 0.08 + 1e-9, 0.05)
                         for y in np.arange(lo[1] + 0.08, hi[1] - 0.08 + 1e-9, 0.05)]).reshape(-1, 2)
        free = np.all(np.linalg.norm(grid[:, None, :] - others[None, :, :], axis=2) >= FREE_SPACE, axis=1)
        free &= np.linalg.norm(grid - np.array(self.sim.robot_pose.p[:2]), axis=1) <= REACH
        if not free.any():
            return preferred
        return grid[free][int(np.argmin(np.linalg.norm(grid[free] - preferred, axis=1)))]

    def _surface_point(self, furniture: str) -> tuple[float, float, float]:
        """A free spot on top of (or inside) a furniture item, towards the robot; for a room
        ("bring the milk to the kitchen"), the floor just in front of the robot."""
        box = self.scene.boxes.get(furniture)
        robot = np.array(self.sim.robot_pose.p[:2])
        if box is None:
            ahead = self.sim.robot_pose.axis(0)[:2]
            spot = robot + (BODY_RADIUS + 0.2) * ahead / max(float(np.linalg.norm(ahead)), 1e-9)
            return (float(spot[0]), float(spot[1]), 0.08)
        centre = (np.array(box.lo[:2]) + np.array(box.hi[:2])) / 2
        toward = robot - centre
        half = (np.array(box.hi[:2]) - np.array(box.lo[:2])) / 2
        n = np.linalg.norm(toward)
        spot = self._free_spot(box, centre + (toward / n * min(0.25, float(np.min(half)) * 0.6) if n > 1e-6 else 0.0))
        kind = self.scene.furniture[furniture].kind
        if kind.door is not None and kind.shelves:  # in the fridge or the cupboard: on the shelf nearest the hand
            top = min(kind.shelves, key=lambda z: abs(z - self.scene.robot.hand[2]))
        elif any(part.holds_xy(spot) for part in self.scene.part_boxes[furniture]):
            top = max(part.hi[2] for part in self.scene.part_boxes[furniture] if part.holds_xy(spot))
        else:
            top = box.hi[2]
        return (float(spot[0]), float(spot[1]), float(top) + 0.08)

    def _hands_of(self, person: str) -> tuple[float, float, float]:
        node = self.scene.places[self.people[person]]
        return (node.xy[0], node.xy[1], 0.9)


def place_nodes(scene: Scene) -> dict[str, str]:
    """Furniture, rooms and place nodes -> the place node the robot stops at to reach them:
    each node (a room is one) itself, each furniture item its first stop. The table that
    :func:`~virbot_vr.core.world.resolve` reads for the planner's rules."""
    nodes = {p.name: p.name for p in scene.places.values()}
    for name in scene.furniture:
        stops = [p.name for p in scene.places.values() if p.stop == name]
        if stops:
            nodes[name] = stops[0]
    return nodes


def measures(scene: Scene) -> dict[str, Measure]:
    """Each object's size and weight as SAPIEN builds it: what "the biggest" compares."""
    return {n: Measure(math.prod(o.kind.size), o.kind.mass, min(o.kind.size)) for n, o in scene.objects.items()}


def planner_for(scene: Scene, vocabulary: Vocabulary) -> Planner:
    """The actions planner over this scene's place graph and furniture."""
    cabinets = [n for n, f in scene.furniture.items() if f.kind.door is not None]
    knowledge = Knowledge(scene.clock, scene.robot.team, scene.quiz)
    return Planner(vocabulary, scene.graph, place_nodes(scene), cabinets, measures=measures(scene),
                   knowledge=knowledge)


QUEUE_LIMIT = 8
"""Goals that may wait for the robot at once. A user giving commands faster than the robot
works would otherwise build a queue it never ends; past the limit the robot says so."""
REFUSAL = "I cannot take more right now. Please ask me again when I have done some of it."
"""What the robot says to a goal over :data:`QUEUE_LIMIT`."""
RESULTS_KEPT = 64
"""Finished goals the robot keeps (the latest): each holds its plan's world model, and a long
session must not grow by one per goal."""


class Robot:
    """The robot: goals queue up and are carried out one after the other, as time passes.

    The queue is bounded (:data:`QUEUE_LIMIT`) and a goal equal to one already waiting is
    merged with it; each refusal and merge is an event, so no goal vanishes without a word.
    """

    def __init__(self, planner: Planner, body: SimBody) -> None:
        self.planner = planner
        self.body = body
        self.queue: list[tuple[float, CD, str]] = []
        """Goals waiting: when each was asked for, the goal, and who asked."""
        self.current: Execution | None = None
        self.started = 0.0
        """When the goal under way began, seconds."""
        self.results: list[Execution] = []
        """The last :data:`RESULTS_KEPT` goals carried out or given up, oldest first."""
        self.dropped: list[CD] = []
        """Goals given up unfinished by :meth:`drop` (the session ran out of time for them)."""
        self._stopped: CD | None = None
        """The goal the STOP waiting first in the queue cancelled, if any."""
        self._previous: tuple[float, CD] | None = None
        """The goal begun last and when it was asked for: a goal of the same command after it
        goes on from it ("go to the desk and count the drinks" counts at the desk)."""

    @property
    def busy(self) -> bool:
        return self.current is not None or bool(self.queue)

    def submit(self, goal: CD, t: float, speaker: str = "user") -> list[Event]:
        """Queue a goal; the events that say what became of it when it is not simply queued.
        A STOP goes first, once :meth:`stop` has cancelled what was under way."""
        if goal.primitive == STOP:
            events, cancelled = self.stop(t)
            self.queue.insert(0, (t, goal, speaker))
            self._stopped = cancelled
            return events
        if any(waiting == goal for _, waiting, _ in self.queue):
            return [Event(t, "planner", goal, "goal merged: the same goal is waiting already",
                          {"goal": str(goal), "merged": True})]
        if len(self.queue) >= QUEUE_LIMIT:
            return [Event(t, "say", CD.of("SPEAK", actor="robot", object=Quote(REFUSAL), to=speaker), REFUSAL,
                          {"refused": str(goal), "to": speaker})]
        self.queue.append((t, goal, speaker))
        return []

    def advance(self, t: float, dt: float) -> list[Event]:
        events: list[Event] = []
        if self.current is None and self.queue:
            said_at, goal, speaker = self.queue.pop(0)
            self.started = t
            after = self._previous[1] if self._previous and self._previous[0] == said_at else None
            self._previous = (said_at, goal)
            stopped, self._stopped = (self._stopped, None) if goal.primitive == STOP else (None, self._stopped)
            self.current = self.planner.start(goal, self.body, t, after, stopped, speaker)
        if self.current is not None:
            events += self.current.advance(t, dt)
            if self.current.done:
                self._retire()
        return events

    def _retire(self) -> None:
        """The goal under way is over: kept among the last results."""
        assert self.current is not None
        self.results.append(self.current)
        del self.results[:-RESULTS_KEPT]
        self.current = None

    def _drop(self, t: float, goals: list[CD], why: str, wanted: bool = False) -> list[Event]:
        """``goals`` given up unfinished, one ``goal dropped`` event each; kept as dropped
        unless the user ``wanted`` them off (told to stop: nothing was left undone)."""
        if not wanted:
            self.dropped += goals
        return [Event(t, "planner", goal, f"goal dropped: {why}", {"goal": str(goal), "ok": False, "dropped": True})
                for goal in goals]

    def stop(self, t: float) -> tuple[list[Event], CD | None]:
        """Told to stop: the goal under way ends ``stopped`` at once (the base stands where it
        is, what the hand holds stays in it) and the goals waiting are dropped, since a stop
        means the user wants none of it now; the events, and the goal cancelled, if any."""
        events: list[Event] = []
        cancelled = None
        if self.current is not None:
            cancelled = self.current.goal
            events += self.current.cancel(t)
            self.body.halt()
            events.append(Event(t, "robot", None, f"(halt robot {self.body.place})", {"ok": True}))
            self._retire()
        events += self._drop(t, [goal for _, goal, _ in self.queue if goal.primitive != STOP], "told to stop",
                             wanted=True)
        self.queue = [q for q in self.queue if q[1].primitive == STOP]
        return events, cancelled

    def drop(self, t: float, why: str, waiting: bool = False) -> list[Event]:
        """Give up the goal under way (and with ``waiting`` every queued one too), one
        ``goal dropped`` event each; what the hand holds stays in it."""
        goals = ([self.current.goal] if self.current is not None else []) + \
            ([goal for _, goal, _ in self.queue] if waiting else [])
        if self.current is not None:
            self.body.doing = None
            self.current = None
        if waiting:
            self.queue.clear()
        return self._drop(t, goals, why)
