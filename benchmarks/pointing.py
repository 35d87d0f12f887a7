"""Pointing accuracy: the user simulator points at random targets from random spots with
angular noise of 0, 3, 7 and 12 degrees (the RMS angle between the pointing ray and the true
direction); perception replays each gesture in SAPIEN and we count the ATTEND CDs that name
the right target.

Targets are the furniture items and the objects, each seen from a spot in its room 1 to
3.5 m away, no more than 55 degrees down, with a clear line of sight (a noise-free ray from
the eyes hits it). Many are ambiguous by nature (a book lying in the middle of the
nightstand, the plate at the centre of the table, pan and dish side by side): a second set
draws only targets whose aim point is at least --separation degrees from every other
thing's as the user sees them, like the spaced targets of published pointing studies.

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

from virbot_vr.replay import replay, shared_sim  # noqa: E402
from virbot_vr.scene import Scene  # noqa: E402
from virbot_vr.usersim import UserSim  # noqa: E402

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


def trials(scene: Scene, n: int, rng: np.random.Generator, min_separation: float = 0.0) -> list[Trial]:
    sim = shared_sim(scene.name)
    sim.reset()
    names = sorted(scene.furniture) + sorted(scene.objects)
    eye = scene.people["mother"].eye_height
    probe = UserSim(scene, "mother", "kitchen")
    out: list[Trial] = []
    while len(out) < n:
        target = names[int(rng.integers(len(names)))]
        thing = scene.furniture.get(target) or scene.objects[target]
        if thing.support and scene.objects[target].inside:
            continue  # behind a closed door
        room = next(r for r in scene.rooms if r.name == thing.room)
        aim = probe.target(target)
        for _ in range(60):
            x0, y0, x1, y1 = room.rect
            xy = (float(rng.uniform(x0 + 0.4, x1 - 0.4)), float(rng.uniform(y0 + 0.4, y1 - 0.4)))
            head = np.array((*xy, eye))
            dist = float(np.linalg.norm(aim - head))
            down = math.degrees(math.asin((head[2] - aim[2]) / dist)) if dist else 90.0
            if not 1.0 <= dist <= 3.5 or down > 55.0 or any(b.contains((*xy, 1.0), 0.25) for b in scene.boxes.values()):
                continue
            hit = sim.raycast(head, aim - head)
            if hit is not None and hit.thing == target and hit.distance >= 1.0:
                start = next(p.name for p in scene.places.values() if p.room == room.name and not p.stop and not p.door)
                others = [probe.target(n) for n in names if n != target]
                sep = min(_angle(aim - head, o - head) for o in others)
                if sep < min_separation:
                    break
                out.append(Trial(target, xy, start, "furniture" if target in scene.furniture else "object", hit.distance,
                                 sep))
                break
    return out


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    c = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def run(trial_list: Sequence[Trial], scene: Scene, noise: float, seed: int) -> dict[str, tuple[int, int]]:
    """(right, total) per target kind and overall."""
    sim = shared_sim(scene.name)
    score: dict[str, list[int]] = {"all": [0, 0], "furniture": [0, 0], "object": [0, 0]}
    for i, tr in enumerate(trial_list):
        aim = UserSim(scene, "mother", tr.start, xy=tr.xy).target(tr.target)
        yaw = math.atan2(aim[1] - tr.xy[1], aim[0] - tr.xy[0])
        u = UserSim(scene, "mother", tr.start, rate_hz=RATE_HZ, seed=seed * 100_003 + i, pointing_noise=noise,
                    xy=tr.xy, yaw=yaw)
        u.wait(0.2)
        u.point(tr.target, seconds=1.2)
        attends = [e.cd.get("TO") for e in replay(u.trajectory(), sim=sim).events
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
    scene = shared_sim().scene
    rng = np.random.default_rng(args.seed)
    sets = {"random": trials(scene, args.trials, rng),
            f"separated >= {args.separation:.0f}°": trials(scene, args.trials, rng, args.separation)}
    ok = True
    for label, trial_list in sets.items():
        mean = sum(t.distance for t in trial_list) / len(trial_list)
        print(f"pointing accuracy, {label} targets: {len(trial_list)} trials, eye-target distance 1.0-3.5 m "
              f"(mean {mean:.2f} m), nearest other thing {min(t.separation for t in trial_list):.1f}° or more")
        print(f"{'noise':>7} {'all':>7} {'furniture':>10} {'objects':>8}  goal")
        for noise in NOISE_DEGREES:
            s = run(trial_list, scene, noise, args.seed)
            share = {k: r / n if n else float("nan") for k, (r, n) in s.items()}
            goal = GOALS.get(noise)
            met = "" if goal is None else (f">= {goal:.0%} " + ("met" if share["all"] >= goal else "missed"))
            if label != "random":
                ok &= goal is None or share["all"] >= goal
            print(f"{noise:>5.0f}°  {share['all']:>6.1%} {share['furniture']:>10.1%} {share['object']:>8.1%}  {met}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
