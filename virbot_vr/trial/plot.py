"""The scored run's per-kind bar plot (PNG), drawn with OpenCV: one bar a command kind, its
share carried out, partly and failed."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import cv2
import numpy as np

from ..core.images import save_png
from .run import OUTCOMES, Trial

COLOURS = {"carried out": (60, 160, 75), "partly": (235, 170, 40), "failed": (200, 60, 50)}
"""RGB of each outcome."""
ROW, LEFT, WIDTH, TOP = 26, 190, 420, 40


def plot(trial: Trial, out: Path) -> None:
    """Write the bar plot of ``trial`` to ``out`` (its folder made)."""
    kinds = trial.by_kind()
    h = TOP + ROW * (len(kinds) + 1) + 40
    img = np.full((h, LEFT + WIDTH + 90, 3), 255, np.uint8)
    font = cv2.FONT_HERSHEY_SIMPLEX
    title = (f"GPSR in {trial.arena}, seed {trial.seed}: {100 * trial.carried_out:.0f}% of "
             f"{len(trial.episodes)} carried out")
    cv2.putText(img, title, (10, 24), font, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    total: Counter[str] = Counter(e.score.outcome for e in trial.episodes)
    for i, (kind, counts) in enumerate([*kinds.items(), ("all", total)]):
        y = TOP + ROW * i
        n = sum(counts.values())
        cv2.putText(img, f"{kind} ({n})", (10, y + 16), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
        x = LEFT
        for outcome in OUTCOMES:
            w = round(WIDTH * counts[outcome] / n)
            if w:
                cv2.rectangle(img, (x, y + 3), (x + w - 1, y + ROW - 5), COLOURS[outcome], -1)
            x += w
        cv2.putText(img, f"{100 * counts['carried out'] / n:.0f}%", (LEFT + WIDTH + 8, y + 16), font, 0.45,
                    (0, 0, 0), 1, cv2.LINE_AA)
    x = LEFT
    for outcome in OUTCOMES:
        cv2.rectangle(img, (x, h - 28), (x + 14, h - 14), COLOURS[outcome], -1)
        cv2.putText(img, outcome, (x + 20, h - 16), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
        x += 130
    save_png(img, out)
