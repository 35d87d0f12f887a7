"""The viewer's static page: its size and how fast it loads in headless Chromium (goals:
under 20 MB, drawn under 3 s), and, with --shots, pictures of the replay at a few moments.

The page is the whole breakfast session (`virbot view --html`). Each load opens it in a
fresh Debian Chromium (SwiftShader WebGL, driven by Playwright; never Playwright's own
browser) and times two things: in the page, navigation start to the first frame drawn after
every command was handled (``window.virbotDrawn``); outside, ``page.goto`` to that moment.

    .venv/bin/python benchmarks/viewer.py [--trajectory breakfast-mother] [--loads 3] [--shots docs] [--plot FILE.png]
"""

from __future__ import annotations

import argparse
import io
import math
import statistics
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from playwright.sync_api import ConsoleMessage, Error

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from virbot_vr.core.files import png_path  # noqa: E402
from virbot_vr.house.loader import load_scene  # noqa: E402
from virbot_vr.viewer.plots import Bar, FigureGroup, figures  # noqa: E402
from virbot_vr.viewer.recorder import record_page  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
GOAL_MB, GOAL_S = 20.0, 3.0

HOUSE = ((5.0, 0.6, 10.0), (5.0, 4.5, 0.0))
"""The whole house from the south, high up: (eye, target), world metres."""
SHOTS = [  # (file, seconds into the session, camera: (eye, target), "kitchen" or "robot-face", what it shows)
    ("viewer-breakfast-07s-asks-for-milk.png", 7.6, HOUSE,
     "the mother asks for the milk; the robot's face is content, its planned path runs from the bedroom"),
    ("viewer-breakfast-16s-milk-from-fridge.png", 16.3, "kitchen",
     "the fridge door open, the mother at it taking the milk; the robot on its way in"),
    ("viewer-breakfast-20s-face-content.png", 20.4, "robot-face",
     "the robot's face, content: it arrived, and says the mother has the milk already"),
    ("viewer-breakfast-33s-robot-holds-bread.png", 33.0, "kitchen",
     "the robot carries the bread (marked) along its path to the kitchen table"),
    ("viewer-breakfast-60s-serves-food.png", 60.5, ((5.3, 2.3, 5.4), (5.2, 5.7, 0.4)),
     "the robot carries the food into the dining room, the rest of its path ahead"),
]


def _three(scene, p: Sequence[float]) -> list[float]:
    """A world point in meshcat's camera frame (y up, the house's middle at the origin)."""
    w, d = scene.size
    return [p[0] - w / 2, p[2], -(p[1] - d / 2)]


def _aim(page, scene, eye: Sequence[float], target: Sequence[float]) -> None:
    e, t = _three(scene, eye), _three(scene, target)
    page.evaluate(f"viewer.camera.position.set({e[0]}, {e[1]}, {e[2]}); viewer.controls.target.set({t[0]}, {t[1]}, "
                  f"{t[2]}); viewer.controls.update(); viewer.set_dirty();")


def _shoot(page, scene, at: float, camera: object) -> bytes:
    page.evaluate(f"viewer.animator.pause(); viewer.animator.seek({at});")
    if isinstance(camera, tuple):
        _aim(page, scene, *camera)
    elif camera == "kitchen":
        cam = scene.cameras["kitchen"]
        _aim(page, scene, cam.position, cam.look_at)
    else:
        x, y, _, yaw = _robot(page)
        head = (x + 0.1 * math.cos(yaw), y + 0.1 * math.sin(yaw), 1.15)
        room = next(r for r in scene.rooms if r.holds(x, y))
        for turn in (0.5, -0.5, 0.9, -0.9, 0.0):  # in front, a little aside, within the robot's room
            eye = (x + 1.3 * math.cos(yaw + turn), y + 1.3 * math.sin(yaw + turn), 1.7)
            x0, y0, x1, y1 = room.rect
            if x0 + 0.3 < eye[0] < x1 - 0.3 and y0 + 0.3 < eye[1] < y1 - 0.3:
                break
        _aim(page, scene, eye, head)
    page.wait_for_timeout(600)
    return page.screenshot()


def _robot(page) -> list[float]:
    """The robot's x, y, z and yaw, read from its node in the page."""
    return page.evaluate("""(() => { const o = viewer.scene_tree.find(["meshcat", "robot"]).object;
        const q = o.quaternion; const yaw = Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
        return [o.position.x, o.position.y, o.position.z, yaw]; })()""")


def _faces(path: Path) -> None:
    """The robot's four expressions side by side, named (docs/viewer-faces.png)."""
    from PIL import Image, ImageDraw

    from virbot_vr.body.face import EXPRESSIONS
    from virbot_vr.viewer.pictures import _font, face_png

    sheet = Image.new("RGB", (4 * 180 + 20, 170), (236, 238, 242))
    draw = ImageDraw.Draw(sheet)
    for i, e in enumerate(EXPRESSIONS):
        face = Image.open(io.BytesIO(face_png(e))).convert("RGBA")
        sheet.paste(face, (20 + i * 180, 12), face)
        draw.text((20 + i * 180 + 80, 145), e, fill=(40, 45, 60), font=_font(18), anchor="mm")
    sheet.save(path, optimize=True)


def _small_png(png: bytes, path: Path) -> None:
    from PIL import Image

    img = Image.open(io.BytesIO(png)).convert("RGB")
    img = img.quantize(colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    img.save(path, optimize=True)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trajectory", default="breakfast-mother")
    ap.add_argument("--loads", type=int, default=3, help="fresh-browser loads timed")
    ap.add_argument("--shots", type=Path, metavar="DIR", help="also save the screenshots of SHOTS here")
    ap.add_argument("--size", default="1024x768", help="browser window, WIDTHxHEIGHT")
    ap.add_argument("--plot", type=png_path, metavar="FILE.png", help="also draw the figures into this PNG")
    args = ap.parse_args(argv)
    if not Path(CHROMIUM).exists():
        print(f"viewer: {CHROMIUM} is not installed")
        return 1
    from playwright.sync_api import sync_playwright

    w, h = (int(v) for v in args.size.split("x"))
    out = Path(tempfile.mkdtemp(prefix="virbot-viewer-")) / f"{args.trajectory}.html"
    t0 = time.perf_counter()
    html = record_page(args.trajectory, out)
    built = time.perf_counter() - t0
    mb = len(html.encode()) / 1e6
    print(f"viewer static page, {args.trajectory}: {mb:.2f} MB (goal < {GOAL_MB:.0f} MB), "
          f"recorded in {built:.1f} s: {out}")
    inside, outside = [], []
    with sync_playwright() as p:
        for i in range(args.loads):
            with tempfile.TemporaryDirectory() as profile:
                ctx = p.chromium.launch_persistent_context(profile, executable_path=CHROMIUM, headless=True,
                                                           args=FLAGS, viewport={"width": w, "height": h})
                page = ctx.new_page()
                errors: list[str] = []

                def page_error(e: Error, errors: list[str] = errors) -> None:
                    errors.append(str(e))

                def console(m: ConsoleMessage, errors: list[str] = errors) -> None:
                    if m.type == "error":
                        errors.append(m.text)

                page.on("pageerror", page_error)
                page.on("console", console)
                t0 = time.perf_counter()
                page.goto(out.as_uri())
                page.wait_for_function("window.virbotDrawn !== undefined", timeout=30000, polling=10)
                outside.append(time.perf_counter() - t0)
                inside.append(page.evaluate("window.virbotDrawn") / 1000)
                print(f"load {i + 1}: drawn {inside[-1]:.2f} s after navigation start (in the page), "
                      f"goto to drawn {outside[-1]:.2f} s; errors: {len(errors) or 'none'}")
                if args.shots and i == 0:
                    scene = load_scene()
                    args.shots.mkdir(parents=True, exist_ok=True)
                    _faces(args.shots / "viewer-faces.png")
                    print(f"  {args.shots / 'viewer-faces.png'}: the robot's expressions")
                    for name, at, camera, what in SHOTS:
                        _small_png(_shoot(page, scene, at, camera), args.shots / name)
                        print(f"  {args.shots / name}: {at:.1f} s, {what}")
                ctx.close()
    worst = max(outside)
    print(f"load time: median {statistics.median(outside):.2f} s, worst {worst:.2f} s goto to drawn "
          f"(in the page: median {statistics.median(inside):.2f} s) (goal < {GOAL_S:.0f} s: "
          f"{'met' if worst < GOAL_S and mb < GOAL_MB else 'missed'})")
    if args.plot:
        loads = [Bar(f"load {i + 1}: goto to drawn", s, " s", GOAL_S, True, ok=s < GOAL_S, text=f"{s:.2f} s")
                 for i, s in enumerate(outside)]
        loads += [Bar(f"load {i + 1}: in the page", s, " s", text=f"{s:.2f} s") for i, s in enumerate(inside)]
        groups = [FigureGroup("fresh-browser loads, seconds", loads),
                  FigureGroup("the static page", [Bar("size", mb, " MB", GOAL_MB, True, ok=mb < GOAL_MB,
                                                      text=f"{mb:.2f} MB")])]
        drawn = figures(f"the viewer's static page, {args.trajectory}", groups, args.plot, columns=2,
                        subtitle=f"headless Chromium (SwiftShader WebGL), {w}x{h}; recorded in {built:.1f} s")
        print(f"plot: {drawn}")
    return 0 if worst < GOAL_S and mb < GOAL_MB else 1


if __name__ == "__main__":
    sys.exit(main())
