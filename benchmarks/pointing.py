"""Pointing accuracy: the user simulator points at random targets from random spots with
angular noise of 0, 3, 7 and 12 degrees (the RMS angle between the pointing ray and the true
direction); perception replays each gesture in SAPIEN and we count the ATTEND CDs that name
the right target.

People look at what they point at, and so does the simulated user: the face is off target
by the same noise as the finger, drawn independently, and perception takes both cues
(``gaze_weight`` in the scene's [perception]). Furniture is pointed at where it stands
apart from the things on and around it (a free stretch of the table, the chair's back), as
``Scene.aim_from`` works out from the user's eyes; perception expects the same.

Targets are the furniture items and the objects, each seen from a spot in its room 1 to
3.5 m away, no more than 55 degrees down, with a clear line of sight (a noise-free ray from
the eyes hits it). Many are ambiguous by nature (a book lying in the middle of the
nightstand, the cup in front of the food on the counter, pan and dish side by side): the
"ideal" column is what an observer that knows every aim point and the noise exactly gets
with the same two cues (the nearest visible aim point to the noisy ray, 50 draws a trial),
the most any reading of the gesture can reach on these targets. A second set draws only
targets whose aim point is at least --separation degrees from every other thing's as the
user sees them, like the spaced targets of published pointing studies.

    .venv/bin/python benchmarks/pointing.py [--trials 200] [--seed 1]
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from virbot_vr.app.house import House  # noqa: E402
from virbot_vr.app.replay import replay  # noqa: E402
from virbot_vr.core.geometry import unit  # noqa: E402
from virbot_vr.house.perception import in_sight, pointing_ray  # noqa: E402
from virbot_vr.house.scene import Scene  # noqa: E402
from virbot_vr.house.usersim import UserSim, off_target  # noqa: E402

NOISE_DEGREES = (0.0, 3.0, 7.0, 12.0)
GOALS = {3.0: 0.98, 7.0: 0.90}
RATE_HZ = 45.0


@dataclass(frozen=True)
class Trial:
    target: str
    xy: tuple[float, float]
    start: str
    """The room's place node (the user stands near it)."""
    kind: str
    """furniture or object."""
    distance: float
    """Metres from the eyes to where a noise-free ray meets the target."""
    separation: float
    """Degrees from the target's aim point to the nearest other thing's, seen from the eyes."""


@dataclass(frozen=True)
class View:
    """Every thing one could point at, as the user at a spot sees it."""

    eye: np.ndarray
    names: list[str]
    aims: np.ndarray
    """Where one points to show each thing from the eye (``UserSim.aim``)."""


def view(scene: Scene, start: str, xy: tuple[float, float]) -> View:
    probe = UserSim(scene, "mother", start, xy=xy)
    names = sorted(scene.furniture) + sorted(scene.objects) + [p for p in scene.people
                                                              if p != "mother" and p in scene.start]
    return View(probe.head(), names, np.array([probe.aim(n) for n in names]))


def trials(house: House, n: int, rng: np.random.Generator, min_separation: float = 0.0) -> list[Trial]:
    scene, sim = house.scene, house.sim
    sim.reset()
    names = sorted(scene.furniture) + sorted(scene.objects)
    eye = scene.people["mother"].eye_height
    out: list[Trial] = []
    while len(out) < n:
        target = names[int(rng.integers(len(names)))]
        thing = scene.furniture.get(target) or scene.objects[target]
        if thing.support and scene.objects[target].inside:
            continue  # behind a closed door
        room = next(r for r in scene.rooms if r.name == thing.room)
        start = next(p.name for p in scene.places.values() if p.room == room.name and not p.stop and not p.door)
        for _ in range(60):
            x0, y0, x1, y1 = room.rect
            xy = (float(rng.uniform(x0 + 0.4, x1 - 0.4)), float(rng.uniform(y0 + 0.4, y1 - 0.4)))
            head = np.array((*xy, eye))
            if any(b.contains((*xy, 1.0), 0.25) for b in scene.boxes.values()):
                continue
            aim = UserSim(scene, "mother", start, xy=xy).aim(target)
            dist = float(np.linalg.norm(aim - head))
            down = math.degrees(math.asin((head[2] - aim[2]) / dist)) if dist else 90.0
            if not 1.0 <= dist <= 3.5 or down > 55.0:
                continue
            hit = sim.raycast(head, aim - head)
            if hit is not None and hit.thing == target and hit.distance >= 1.0:
                v = view(scene, start, xy)
                i = v.names.index(target)
                sep = min(_angle(aim - head, o - head) for j, o in enumerate(v.aims) if j != i)
                if sep < min_separation:
                    break
                kind = "furniture" if target in scene.furniture else "object"
                out.append(Trial(target, xy, start, kind, hit.distance, sep))
                break
    return out


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    c = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def ideal(trial_list: Sequence[Trial], house: House, noise: float, seed: int, draws: int = 50) -> float:
    """The share an observer knowing every aim point and the noise would get right with the
    finger and the face (fused as perception fuses them): nearest visible aim point wins."""
    scene, sim = house.scene, house.sim
    rng = np.random.default_rng(seed)
    sigma = math.radians(noise) / math.sqrt(2.0)
    right = 0
    for tr in trial_list:
        v = view(scene, tr.start, tr.xy)
        seen = np.array([in_sight(sim, v.eye, n, a, n in scene.furniture) for n, a in zip(v.names, v.aims)])
        seen[v.names.index(tr.target)] = True
        rays = np.array([unit(a - v.eye) for a in v.aims[seen]])
        names = [n for n, s in zip(v.names, seen) if s]
        true = unit(v.aims[v.names.index(tr.target)] - v.eye)
        for _ in range(draws):
            ray = pointing_ray(off_target(true, sigma, rng), off_target(true, sigma, rng), scene.perception)
            right += names[int(np.argmax(rays @ ray))] == tr.target
    return right / (draws * len(trial_list))


def run(trial_list: Sequence[Trial], house: House, noise: float, seed: int) -> dict[str, tuple[int, int]]:
    """(right, total) per target kind and overall."""
    scene, sim = house.scene, house.sim
    score: dict[str, list[int]] = {"all": [0, 0], "furniture": [0, 0], "object": [0, 0]}
    for i, tr in enumerate(trial_list):
        aim = UserSim(scene, "mother", tr.start, xy=tr.xy).aim(tr.target)
        yaw = math.atan2(aim[1] - tr.xy[1], aim[0] - tr.xy[0])
        u = UserSim(scene, "mother", tr.start, rate_hz=RATE_HZ, seed=seed * 100_003 + i, pointing_noise=noise,
                    gaze_noise=noise, xy=tr.xy, yaw=yaw)
        u.wait(0.2)
        u.point(tr.target, seconds=1.2)
        attends = [e.cd.get("TO") for e in replay(house, u.trajectory(), sim=sim).events
                   if e.cd is not None and e.cd.primitive == "ATTEND"]
        right = int(bool(attends) and attends[0] == tr.target)
        for key in ("all", tr.kind):
            score[key][0] += right
            score[key][1] += 1
    return {k: (v[0], v[1]) for k, v in score.items()}


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--separation", type=float, default=20.0,
                    help="degrees between a target and its neighbours in the separated set")
    args = ap.parse_args(argv)
    house = House()
    rng = np.random.default_rng(args.seed)
    sets = {"random": trials(house, args.trials, rng),
            f"separated >= {args.separation:.0f}°": trials(house, args.trials, rng, args.separation)}
    ok = True
    for label, trial_list in sets.items():
        mean = sum(t.distance for t in trial_list) / len(trial_list)
        print(f"pointing accuracy, {label} targets: {len(trial_list)} trials, eye-target distance 1.0-3.5 m "
              f"(mean {mean:.2f} m), nearest other thing {min(t.separation for t in trial_list):.1f}° or more; "
              f"finger and face each off by the noise")
        print(f"{'noise':>7} {'all':>7} {'furniture':>10} {'objects':>8} {'ideal':>7}  goal")
        for noise in NOISE_DEGREES:
            s = run(trial_list, house, noise, args.seed)
            share = {k: r / n if n else float("nan") for k, (r, n) in s.items()}
            best = ideal(trial_list, house, noise, args.seed)
            goal = GOALS.get(noise)
            met = "" if goal is None else (f">= {goal:.0%} " + ("met" if share["all"] >= goal else "missed"))
            if label != "random":
                ok &= goal is None or share["all"] >= goal
            print(f"{noise:>5.0f}°  {share['all']:>6.1%} {share['furniture']:>10.1%} {share['object']:>8.1%} "
                  f"{best:>7.1%}  {met}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
