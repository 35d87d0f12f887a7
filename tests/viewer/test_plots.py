"""The session plots (viewer/plots.py): a short bundled replay drawn as a timeline and a path
plot. The PNGs decode at their size; each timeline row with events has its marks and a row
without has none; the path plot draws the user's path from where they started, the robot's
from its start, the pointing ray to its hit; watching the session changes no event; the
same session gives the same bytes."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from virbot_vr.app.dialogue import run_dialogue
from virbot_vr.app.house import House
from virbot_vr.core.cd import parse
from virbot_vr.core.events import Event, json_line
from virbot_vr.viewer.plots import (
    BACKGROUND,
    GRID,
    MARK,
    RAY,
    ROBOT,
    ROWS,
    SHADE,
    USER,
    PathLayout,
    PlotRecorder,
    TimelineLayout,
    paths,
    short_act,
    short_cd,
    timeline,
)

SHORT = "put-that-there"
"""11.7 s of user (she walks to the living room, says "put the newspaper over there" and
points at the coffee table), then about 42 s of the robot fetching it: no reply, no answer."""


@pytest.fixture(scope="module")
def plotted(house: House, tmp_path_factory: pytest.TempPathFactory) -> tuple[PlotRecorder, Path, Path]:
    rec = PlotRecorder()
    house.replay(SHORT, on_event=rec.on_event, keep_events=False, sim=rec.watch(house.sim))
    out = tmp_path_factory.mktemp("plots")
    line, top = rec.write(out, "ptt")
    return rec, line, top


def _bgr(rgb: tuple[int, int, int]) -> np.ndarray:
    return np.array(rgb[::-1], np.uint8)


def _near(img: np.ndarray, xy: tuple[int, int], rgb: tuple[int, int, int], r: int = 6) -> int:
    """Pixels of exactly ``rgb`` within ``r`` px of ``xy``."""
    x, y = xy
    patch = img[max(0, y - r):y + r + 1, max(0, x - r):x + r + 1]
    return int(np.all(patch == _bgr(rgb), axis=2).sum())


def test_the_pngs_decode_at_their_size_and_are_not_blank(plotted: tuple[PlotRecorder, Path, Path],
                                                         house: House) -> None:
    _, line, top = plotted
    a, b = cv2.imread(str(line)), cv2.imread(str(top))
    assert a is not None and a.shape == (600, 1600, 3)
    lay = PathLayout(house.scene.size)
    assert b is not None and b.shape == (lay.height, lay.width, 3)
    for img in (a, b):
        assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # text, marks, antialiasing: not a blank page


def _drawn(img: np.ndarray) -> np.ndarray:
    """Where anything is drawn but the rows' backgrounds, the time grid and the marks across it."""
    plain = [_bgr(c) for c in (BACKGROUND, SHADE, GRID, MARK)]
    return ~np.any([np.all(img == c, axis=2) for c in plain], axis=0)


def test_each_row_with_events_has_marks_and_a_row_without_has_none(plotted: tuple[PlotRecorder, Path, Path]) -> None:
    rec, line, _ = plotted
    img = cv2.imread(str(line))
    span = float(np.ceil((max(e.t for e in rec.events) + 0.5) / 5) * 5)
    lay = TimelineLayout(span=span)
    sources = {e.source for e in rec.events}
    assert {"speech", "language", "perception", "fusion", "script", "planner", "robot"} <= sources
    assert not sources & {"say", "answer", "world"}
    for i, (source, _) in enumerate(ROWS):
        y0, y1 = lay.row(i)
        drawn = _drawn(img[y0:y1, lay.left + 1:lay.width - lay.right])
        if source in sources:
            assert drawn[3:17].any(axis=0).sum() >= 8, source  # marks in the row's band
        else:
            assert not drawn.any(), source


def test_the_path_plot_draws_the_user_the_robot_and_the_ray(plotted: tuple[PlotRecorder, Path, Path],
                                                            house: House) -> None:
    rec, _, top = plotted
    img = cv2.imread(str(top))
    lay = PathLayout(house.scene.size)
    start = rec.poses[0].head.p
    assert _near(img, lay.px(start), USER) > 10
    assert _near(img, lay.px(house.scene.places["bedroom"].xy), ROBOT) > 10  # the robot starts in the bedroom
    attend = next(e for e in rec.events if e.cd is not None and e.cd.primitive == "ATTEND")
    assert _near(img, lay.px(attend.data["hit"]), RAY) > 10
    # she walked from the kitchen through the dining room to the living room: the path is drawn all along
    living = next(r for r in house.scene.rooms if r.name == "living-room")
    assert living.holds(*rec.poses[-1].head.p[:2])
    mid = rec.poses[len(rec.poses) // 2].head.p
    assert _near(img, lay.px(mid), USER, 3) > 0


def test_watching_the_session_changes_no_event(plotted: tuple[PlotRecorder, Path, Path], house: House) -> None:
    rec, _, _ = plotted
    plain = house.replay(SHORT)
    assert [json_line(e) for e in rec.events] == [json_line(e) for e in plain.events if e.source != "world"]


def test_the_same_session_gives_the_same_bytes(plotted: tuple[PlotRecorder, Path, Path], house: House,
                                               tmp_path: Path) -> None:
    _, line, top = plotted
    again = PlotRecorder()
    house.replay(SHORT, on_event=again.on_event, keep_events=False, sim=again.watch(house.sim))
    line2, top2 = again.write(tmp_path, "ptt")
    assert line2.read_bytes() == line.read_bytes()
    assert top2.read_bytes() == top.read_bytes()


def test_without_a_sampled_path_the_robot_goes_place_to_place(plotted: tuple[PlotRecorder, Path, Path],
                                                              house: House, tmp_path: Path) -> None:
    rec, _, _ = plotted
    out = paths(house.scene, rec.poses, rec.events, tmp_path / "p.png")
    img = cv2.imread(str(out))
    lay = PathLayout(house.scene.size)
    for place in ("bedroom", "door-dining-bed", "dining-room", "shelf", "coffee-table"):
        assert _near(img, lay.px(house.scene.places[place].xy), ROBOT) > 0, place


def test_crowded_labels_stay_in_their_lanes(tmp_path: Path) -> None:
    """Forty utterances 0.1 s apart: the labels that find no room are left out, the marks
    stay, and nothing spills into the rows below."""
    said = [Event(0.1 * k, "speech", None, "", {"nbest": [[f"robot bring the milk number {k}", 0.9]]})
            for k in range(40)]
    out = timeline(said, tmp_path / "t.png", size=(800, 400))
    img = cv2.imread(str(out))
    lay = TimelineLayout(800, 400, 5.0)
    y0, y1 = lay.row(0)
    assert _drawn(img[y0:y1, lay.left + 1:]).any(axis=0).sum() > 100
    assert not _drawn(img[y1:lay.height - lay.bottom, lay.left + 1:lay.width - lay.right]).any()


def test_short_forms() -> None:
    assert short_cd(parse("(ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO mother))")) == "ATRANS milk -> mother"
    assert short_cd(parse("(PTRANS (ACTOR mother) (OBJECT mother) (FROM kitchen) (TO fridge))")) == "PTRANS -> fridge"
    assert short_cd(parse("(ATTEND (ACTOR mother) (OBJECT hand) (TO coffee-table))")) == "ATTEND -> coffee-table"
    assert short_act("(move robot bedroom nightstand) around an obstacle (1 waypoints)") == "move nightstand"
    assert short_act("(grasp bread counter robot-hand)") == "grasp bread counter"
    assert short_act("(look eyes robot shelf)") == "look shelf"


def test_a_session_of_turns_is_watched_too(house: House, tmp_path: Path) -> None:
    """``virbot session --plot``: the user simulator's frames reach the recorder as a
    replay's do (the Sim watched through run_dialogue's ``sim``)."""
    rec = PlotRecorder()
    run_dialogue(house, ["walk fridge"], "mother", on_event=rec.on_event, sim=rec.watch(house.sim))
    _, top = rec.write(tmp_path, "walk")
    img = cv2.imread(str(top))
    lay = PathLayout(house.scene.size)
    assert len(rec.poses) > 10
    assert _near(img, lay.px(house.scene.places["kitchen"].xy), USER) > 10
    assert math.dist(rec.poses[-1].head.p[:2], house.scene.places["fridge"].xy) < 0.5


def test_virbot_replay_and_session_plot(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from virbot_vr.cli import main

    assert main(["replay", "put-that-there", "-q", "--plot", str(tmp_path)]) == 0
    turns = tmp_path / "turns.txt"
    turns.write_text("say robot go to the kitchen\nwait\n")
    assert main(["session", str(turns), "-q", "--plot", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert names == ["put-that-there-paths.png", "put-that-there-timeline.png", "turns-paths.png",
                     "turns-timeline.png"]
    for name in names:
        assert cv2.imread(str(tmp_path / name)) is not None
