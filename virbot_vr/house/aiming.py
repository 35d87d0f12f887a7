"""Where things are and where people point: the geometry queries of a :class:`~.scene.Scene`.

What a point rests on, the room under it, each furniture item's boxes, and the point of an
item a person in the house would point at from where they stand (``aim_from``). The user
simulator points with these and perception expects the same, which is what tells two
neighbouring things apart.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from functools import cached_property
from types import MappingProxyType

import numpy as np

from ..core.geometry import Point, angles_from, facing_samples, segments_blocked, unit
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

    @cached_property
    def _occluders(self) -> tuple[np.ndarray, np.ndarray]:
        """Every furniture part's box, as (lo, hi) rows: what hides a point from the eyes."""
        parts = [b for boxes in self.part_boxes.values() for b in boxes]
        return np.array([b.lo for b in parts], dtype=float), np.array([b.hi for b in parts], dtype=float)

    def aim_from(self, furniture: str, eye: Point, others: np.ndarray) -> np.ndarray:
        """Where someone at ``eye`` points to show a furniture item: the point of it in
        sight that stands furthest (up to 12 degrees) from every other thing one could
        mean (``others``: objects, people; and the other furniture's aim points), nearest
        its middle among equals. People point at a free stretch of a table, not at the
        plate in its middle, and at a chair's back when the table hides its seat; perception
        expects the same, which is what tells the two apart."""
        e = np.asarray(eye, dtype=float)
        box = self.boxes[furniture]
        samples = np.vstack([facing_samples(b, e) for b in self.part_boxes[furniture]])
        c, half = (np.array(box.lo) + box.hi) / 2, (np.array(box.hi) - box.lo) / 2
        off = np.abs(samples - c) / half
        # One points at a table's top, a cabinet's body: not at legs, plinths or rims.
        if self.furniture[furniture].kind.aim == "top":
            level = top_under(self.furniture[furniture], (float(c[0]), float(c[1]))) or box.hi[2]
            body = samples[:, 2] >= level - 0.02
        else:
            body = off[:, 2] <= 0.6
        samples = samples[body & (off[:, 0] <= 0.8) & (off[:, 1] <= 0.8)]
        lo, hi = self._occluders
        span_lo, span_hi = np.minimum(e, box.lo), np.maximum(e, box.hi)
        between = np.all((lo <= span_hi) & (hi >= span_lo), axis=1)
        samples = samples[~segments_blocked(e, samples, lo[between], hi[between])]
        i = self._furniture_index[furniture]
        home = self.furniture_aims[i]
        if not len(samples):
            return home
        rivals = np.vstack([np.asarray(others, dtype=float).reshape(-1, 3), np.delete(self.furniture_aims, i, 0)])
        cos = unit(samples - e) @ unit(rivals - e).T
        clearance = np.arccos(np.clip(cos.max(axis=1), -1.0, 1.0))
        # Clearance beyond 12 degrees buys nothing; each degree from the middle costs 0.2.
        score = np.minimum(clearance, math.radians(12.0)) - 0.2 * angles_from(e, samples, home - e)
        return samples[int(np.argmax(score))]

    @cached_property
    def furniture_aims(self) -> np.ndarray:
        """Each furniture item's fixed aim point (``aim_point``), rows in ``furniture`` order."""
        return np.array([self.aim_point(n) for n in self.furniture])

    @cached_property
    def _furniture_index(self) -> Mapping[str, int]:
        return {n: i for i, n in enumerate(self.furniture)}
