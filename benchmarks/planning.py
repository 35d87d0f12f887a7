"""Planning latency: goal CD to complete plan, CLIPS rules and Dijkstra included.

The robot's motion is left out (it takes simulated seconds, not computation): a body that
carries each micro-instruction out at once stands in for the simulation, so what is timed is
the planner's own work. First the paper's two examples in the kitchen house (target: median
under 20 ms), then synthetic houses of 1,000 and 10,000 places with 1,000 objects, to show
how the cost grows. Prints its figures; `main()` is what `virbot eval` calls.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from dataclasses import dataclass, field, replace

import networkx as nx

from virbot_vr.body.robot import place_nodes
from virbot_vr.core.cd import CD, parse
from virbot_vr.core.files import png_path
from virbot_vr.core.vocabulary import Vocabulary, make_entry
from virbot_vr.core.world import WorldState
from virbot_vr.house.loader import load_scene
from virbot_vr.language.understanding import load_language
from virbot_vr.mind.planner import Outcome, Planner, Status
from virbot_vr.viewer.plots import Bar, FigureGroup, figures, short_cd

PAPER = ["(PTRANS (ACTOR robot) (OBJECT robot) (FROM bedroom) (TO kitchen))",
         "(ATRANS (ACTOR robot) (OBJECT newspaper) (TO father) (FROM shelf))"]


@dataclass
class InstantBody:
    """Carries every micro-instruction out at once, on a world state."""

    state: WorldState
    start: WorldState = field(init=False)

    def __post_init__(self) -> None:
        self.start = self.state

    def begin(self, op: str, obj: str, from_: str, to: str) -> Outcome | None:
        s = self.state
        if op == "move":
            s = s.moved("robot", to)
        elif op == "grasp":
            s = s.moved(obj, "robot")
        elif op in ("place", "hand-over"):
            s = s.moved(obj, to)
        elif op == "open":
            s = replace(s, open=s.open | {obj})
        self.state = s
        return Outcome(Status.OK)

    def update(self, dt: float) -> Outcome | None:
        return None

    def world(self) -> WorldState:
        return self.state


def time_goal(planner: Planner, body: InstantBody, goal: CD) -> tuple[float, bool]:
    body.state = body.start
    planner.movements.blocked.clear()
    t0 = time.perf_counter()
    run = planner.start(goal, body)
    assert run.done, "an instant body finishes every plan at once"
    return time.perf_counter() - t0, run.ok


def kitchen() -> tuple[Planner, InstantBody]:
    scene = load_scene()
    language = load_language()
    cabinets = [n for n, f in scene.furniture.items() if f.kind.door is not None]
    return Planner(language.vocabulary, scene.graph, place_nodes(scene), cabinets), InstantBody(scene.initial_world())


def synthetic(places: int, objects: int, seed: int = 7) -> tuple[Planner, InstantBody, list[CD]]:
    """A grid of rooms (each a node) with furniture stops hanging off them."""
    rng = random.Random(seed)
    side = max(2, int(places ** 0.5))
    g = nx.grid_2d_graph(side, side)
    g = nx.relabel_nodes(g, {n: f"p{n[0]}-{n[1]}" for n in g.nodes})
    for a, b in g.edges:
        g.edges[a, b]["length"] = 1.0 + rng.random()
    nodes = sorted(g.nodes)
    entries = {n: make_entry(n, "furniture") for n in nodes}
    names = [f"thing{i}" for i in range(objects)]
    entries.update({n: make_entry(n, "object") for n in names})
    entries["robot"] = make_entry("robot", "robot", hands="robot-hand")
    entries["father"] = make_entry("father", "person")
    at = {n: rng.choice(nodes) for n in names}
    at["robot"] = nodes[0]
    at["father"] = nodes[-1]
    world = WorldState(at=at, room_of={n: n for n in nodes}, agents=frozenset({"robot", "father"}))
    planner = Planner(Vocabulary(entries), g, {n: n for n in nodes})
    goals = [parse(f"(PTRANS (ACTOR robot) (OBJECT robot) (TO {nodes[-1]}))"),
             parse(f"(ATRANS (ACTOR robot) (OBJECT {names[0]}) (TO father))")]
    return planner, InstantBody(world), goals


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=50, help="timed runs per goal")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the table's figures into this PNG")
    args = ap.parse_args(argv)
    bars: list[Bar] = []
    planner, body = kitchen()
    print("planning: goal CD to complete plan (CLIPS rules + Dijkstra; motion left out)")
    for text in PAPER:
        goal = parse(text)
        times = [time_goal(planner, body, goal)[0] * 1000 for _ in range(args.repeat)]
        ok = time_goal(planner, body, goal)[1]
        med = statistics.median(times)
        p95 = sorted(times)[int(0.95 * len(times)) - 1]
        kitchen_places = len(planner.movements.graph)
        bars += [Bar(f"kitchen ({kitchen_places} places) {short_cd(goal)}: median", med, " ms", 20.0, at_most=True,
                     ok=ok and med < 20, text=f"{med:.2f} ms" + ("" if ok else " FAILED")),
                 Bar(f"kitchen ({kitchen_places} places) {short_cd(goal)}: p95", p95, " ms", text=f"{p95:.2f} ms")]
        print(f"  kitchen ({len(planner.movements.graph)} places)  {text[:60]:62} median {med:6.2f} ms  "
              f"p95 {p95:6.2f} ms  {'ok' if ok else 'FAILED'}  "
              f"target 20 ms: {'met' if med < 20 else 'MISSED'}")
    for places in (1_000, 10_000):
        planner, body, goals = synthetic(places, 1_000)
        for goal in goals:
            times = [time_goal(planner, body, goal)[0] * 1000 for _ in range(max(3, args.repeat // 10))]
            t0 = time.perf_counter()
            planner.movements.best_global_path(*_ends(planner, goal, body))
            dijkstra = (time.perf_counter() - t0) * 1000
            med = statistics.median(times)
            grid = f"grid ({len(planner.movements.graph):,} places) {short_cd(goal)}"
            bars += [Bar(f"{grid}: median", med, " ms", text=f"{med:.2f} ms"),
                     Bar(f"{grid}: one Dijkstra", dijkstra, " ms", text=f"{dijkstra:.2f} ms")]
            print(f"  grid ({len(planner.movements.graph):>6} places, 1,000 objects)  {str(goal)[:48]:50} "
                  f"median {med:8.2f} ms  (one Dijkstra {dijkstra:6.2f} ms)")
    if args.plot:
        group = FigureGroup("goal CD to complete plan (CLIPS rules + Dijkstra; motion left out)", bars, log=True)
        drawn = figures("planning latency", [group], args.plot, subtitle=f"{args.repeat} timed runs per kitchen goal")
        print(f"plot: {drawn}")
    return 0


def _ends(planner: Planner, goal: CD, body: InstantBody) -> tuple[str, str]:
    at = body.start.at
    target = goal.get("TO") if goal.primitive == "PTRANS" else at[str(goal.get("OBJECT"))]
    return at["robot"], str(target)


if __name__ == "__main__":
    raise SystemExit(main())
