"""Where things are: the geometry queries of a :class:`~.scene.Scene`.

What a point rests on, the room under it, each furniture item's boxes, and its fixed aim
point (where one looks at it). How people point is the user simulator's own
(:mod:`.pointer`); how a gesture is read is perception's: the two share no model.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from types import MappingProxyType

import numpy as np

from ..core.geometry import Point
from .model import Box3, Placed, Room, top_under, world_box


class Aiming:
    """The geometry queries :class:`~.scene.Scene` inherits (its fields, declared here for
    the type checker, are the scene's)."""

    rooms: tuple[Room, ...]
    furniture: Mapping[str, Placed]

    def room_at(self, x: float, y: float) -> str:
        """The room holding a floor point, or "" outside the house."""
        for r in self.rooms:
            if r.holds(x, y):
                return r.name
        return ""

    @cached_property
    def boxes(self) -> Mapping[str, Box3]:
        """World bounding box of each furniture item (its door shut)."""
        return MappingProxyType({n: world_box(f.pose, f.kind.parts) for n, f in self.furniture.items()})

    @cached_property
    def part_boxes(self) -> Mapping[str, tuple[Box3, ...]]:
        """World bounding box of each part of each furniture item."""
        return MappingProxyType({n: tuple(world_box(f.pose, (p,)) for p in f.kind.parts)
                                 for n, f in self.furniture.items()})

    @cached_property
    def part_rows(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every furniture part's box as rows (lo, hi) and the name of the item it belongs
        to: what may hide a point from the eyes."""
        rows = [(b.lo, b.hi, n) for n, boxes in self.part_boxes.items() for b in boxes]
        return (np.array([r[0] for r in rows], dtype=float).reshape(-1, 3),
                np.array([r[1] for r in rows], dtype=float).reshape(-1, 3), np.array([r[2] for r in rows]))

    def support_at(self, point: Point) -> str:
        """What a thing whose centre is at ``point`` rests in or on: a cabinet holding it, the
        furniture whose surface is just under it, else the room (the floor)."""
        best, best_top = "", -1.0
        for name, box in self.boxes.items():
            if self.furniture[name].kind.shape == "cabinet" and box.contains(point, 0.01):
                return name
            if not box.holds_xy(point, 0.03):
                continue
            for part in self.part_boxes[name]:
                top = part.hi[2]
                if part.holds_xy(point, 0.03) and top - 0.05 <= point[2] <= top + 0.4 and top > best_top:
                    best, best_top = name, top
        return best or self.room_at(point[0], point[1])

    def aim_point(self, furniture: str) -> np.ndarray:
        """Where people point at a furniture item (objects: their centre, wherever they are)."""
        box = self.boxes[furniture]
        centre = (np.array(box.lo) + np.array(box.hi)) / 2
        if self.furniture[furniture].kind.aim == "top":
            centre[2] = top_under(self.furniture[furniture], (float(centre[0]), float(centre[1]))) or box.hi[2]
        return centre
