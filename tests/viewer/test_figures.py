"""A benchmark's figures as bars (viewer/plots.figures): the PNG decodes at the width asked for
and a height that grows with the bars, draws something, paints a missed goal's bar in the
missed colour and a met one in the met colour, takes a log axis over orders of magnitude, and
gives the same bytes for the same figures."""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np
import pytest

from virbot_vr.core.files import png_path
from virbot_vr.viewer.plots import MET, MISSED, PLAIN, Bar, FigureGroup, figures


def _groups() -> list[FigureGroup]:
    dev = FigureGroup("dev: kitchen", [Bar("take this", 96.7, "%", 95), Bar("wrong", 1.0, "%", 2, at_most=True)])
    test = FigureGroup("test: Tlalpan2026", [Bar("take this", 80.0, "%", 95), Bar("wrong", 3.0, "%", 2, at_most=True)])
    timing = FigureGroup("planning", [Bar("100 places", 0.8, " ms"), Bar("100,000 places", 2500.0, " ms")], log=True)
    return [dev, test, timing]


def _read(path: Path) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert img is not None, "the PNG decodes"
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _has(img: np.ndarray, rgb: tuple[int, int, int]) -> int:
    return int(np.all(img == np.array(rgb, np.uint8), axis=2).sum())


def test_figures_draw_every_bar_in_its_goal_colour(tmp_path: Path) -> None:
    out = figures("deixis", _groups(), tmp_path / "sub" / "figures.png", columns=2, subtitle="30 episodes")
    assert out == tmp_path / "sub" / "figures.png"
    img = _read(out)
    assert img.shape[1] == 1000 and 200 < img.shape[0] < 700
    assert (img < 250).any(axis=2).mean() > 0.05  # words, bars and axes, not a blank page
    assert _has(img, MISSED) > 500  # the test split's "take this" (80% < 95%) and "wrong" (3% > 2%)
    assert _has(img, MET) > 500
    assert _has(img, PLAIN) > 200  # the timings, which have no goal


def test_a_missed_goal_alone_is_drawn_missed(tmp_path: Path) -> None:
    group = FigureGroup("g", [Bar("slow", 250.0, " ms", 100.0, at_most=True)])
    img = _read(figures("one bar", [group], tmp_path / "one.png"))
    assert _has(img, MISSED) > 500 and _has(img, MET) == 0 and _has(img, PLAIN) == 0
    assert Bar("ok", 1.0, goal=2.0, at_most=True).met
    assert Bar("exit 1", 1.0, goal=2.0, at_most=True, ok=False).met is False  # the table said missed


def test_more_bars_make_a_taller_picture(tmp_path: Path) -> None:
    few = _read(figures("t", [FigureGroup("g", [Bar("a", 1.0)])], tmp_path / "few.png", width=800))
    many = _read(figures("t", [FigureGroup("g", [Bar(f"b{i}", float(i)) for i in range(12)])], tmp_path / "many.png",
                         width=800))
    assert few.shape[1] == many.shape[1] == 800 and many.shape[0] > few.shape[0] + 200


def test_the_same_figures_give_the_same_bytes(tmp_path: Path) -> None:
    a = figures("same", _groups(), tmp_path / "a.png", columns=2).read_bytes()
    b = figures("same", _groups(), tmp_path / "b.png", columns=2).read_bytes()
    assert a == b


def test_odd_figures_still_draw(tmp_path: Path) -> None:
    """An empty group, a negative value, a zero on a log axis, a value past the axis's end."""
    groups = [FigureGroup("empty", []), FigureGroup("memory", [Bar("growth", -3.5, " MB", 30, at_most=True)]),
              FigureGroup("log", [Bar("none", 0.0, " ms"), Bar("some", 12.0, " ms")], log=True),
              FigureGroup("capped", [Bar("over", 250.0, "%")], limit=100)]
    img = _read(figures("odd", groups, tmp_path / "odd.png", columns=3))
    assert img.shape[1] == 1000 and _has(img, MET) > 0


def test_png_path_takes_png_files_only() -> None:
    assert png_path("out/figures.PNG") == Path("out/figures.PNG")
    with pytest.raises(argparse.ArgumentTypeError):
        png_path("figures.jpg")
