"""The viewer's pictures, drawn with PIL: the robot's face, the caption panel, room labels.

Plain PNG bytes, cached by what they show; :mod:`.stage` puts them on planes in the scene.
"""

from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import Any

from PIL import Image, ImageDraw, ImageFont

# ---------------------------------------------------------------------------- the face

@cache
def face_png(expression: str, width: int = 160, height: int = 120) -> bytes:
    """The robot's face as a PNG: a dark screen with light eyes and mouth."""
    s = 4  # draw large, shrink: smooth edges
    w, h = width * s, height * s
    img = Image.new("RGBA", (w, h), (0, 0, 0, 0))
    d = ImageDraw.Draw(img)
    d.rounded_rectangle((0, 0, w - 1, h - 1), radius=18 * s, fill=(22, 30, 46, 255), outline=(90, 100, 120, 255),
                        width=3 * s)
    ink = {"neutral": (150, 220, 255), "attentive": (120, 255, 200), "content": (255, 220, 110),
           "puzzled": (255, 150, 120)}[expression]
    lw = 7 * s
    ex, ey, er = (0.3 * w, 0.7 * w), 0.4 * h, 0.11 * h
    if expression == "content":
        for x in ex:  # happy closed eyes: arcs bent up
            d.arc((x - er * 1.3, ey - er, x + er * 1.3, ey + er * 1.4), 200, 340, fill=ink, width=lw)
        d.arc((0.3 * w, 0.45 * h, 0.7 * w, 0.82 * h), 20, 160, fill=ink, width=lw)
    elif expression == "attentive":
        for x in ex:  # wide open eyes, brows up
            d.ellipse((x - er * 1.25, ey - er * 1.25, x + er * 1.25, ey + er * 1.25), fill=ink)
            d.ellipse((x - er * 0.45, ey - er * 0.45, x + er * 0.45, ey + er * 0.45), fill=(22, 30, 46))
            d.line((x - er * 1.3, ey - er * 2.2, x + er * 1.3, ey - er * 2.4), fill=ink, width=lw // 2)
        d.ellipse((0.45 * w, 0.68 * h, 0.55 * w, 0.82 * h), outline=ink, width=lw // 2)
    elif expression == "puzzled":
        d.ellipse((ex[0] - er, ey - er, ex[0] + er, ey + er), fill=ink)
        d.ellipse((ex[1] - er * 0.7, ey - er * 0.5, ex[1] + er * 0.7, ey + er * 0.5), fill=ink)
        d.line((ex[0] - er * 1.4, ey - er * 2.6, ex[0] + er * 1.4, ey - er * 1.8), fill=ink, width=lw // 2)
        d.line((ex[1] - er * 1.4, ey - er * 1.4, ex[1] + er * 1.4, ey - er * 1.6), fill=ink, width=lw // 2)
        pts = [(0.32 * w + i * 0.04 * w, 0.74 * h + (0.035 * h if i % 2 else -0.035 * h)) for i in range(10)]
        d.line(pts, fill=ink, width=lw // 2, joint="curve")
        font = _font(int(0.3 * h))
        d.text((0.86 * w, 0.2 * h), "?", fill=ink, font=font, anchor="mm")
    else:
        for x in ex:
            d.ellipse((x - er, ey - er, x + er, ey + er), fill=ink)
        d.line((0.38 * w, 0.72 * h, 0.62 * w, 0.72 * h), fill=ink, width=lw // 2)
    return _png(img.resize((width, height), Image.Resampling.LANCZOS))


@cache
def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    for name in ("DejaVuSansMono.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"):
        with contextlib.suppress(OSError):
            return ImageFont.truetype(name, size)
    return ImageFont.load_default(size)


def _png(img: Image.Image) -> bytes:
    buf = io.BytesIO()
    img.save(buf, "PNG", optimize=True)
    return buf.getvalue()


# ---------------------------------------------------------------------------- the caption

@dataclass(frozen=True)
class Caption:
    """What the caption panel says at one moment."""

    heard: str = ""
    understood: str = ""
    script: str = ""
    doing: str = ""
    says: str = ""
    face: str = "neutral"

    def lines(self) -> list[tuple[str, str]]:
        return [("heard", self.heard), ("CD", self.understood), ("script", self.script),
                ("robot", self.doing), ("says", self.says)]


PANEL_PX = (1024, 176)


@lru_cache(maxsize=512)
def caption_png(caption: Caption) -> bytes:
    """The caption panel as a PNG: the face on the left, five labelled lines."""
    w, h = PANEL_PX
    img = Image.new("RGBA", (w, h), (16, 20, 28, 205))
    d = ImageDraw.Draw(img)
    face = Image.open(io.BytesIO(face_png(caption.face, 120, 90)))
    img.alpha_composite(face, (14, 22))
    small, font = _font(15), _font(18)
    d.text((74, 128), caption.face, fill=(200, 205, 215), font=small, anchor="ma")
    x0, label_w = 150, 70
    room = (w - x0 - label_w - 12)
    for i, (label, text) in enumerate(caption.lines()):
        y = 12 + i * 31
        d.text((x0, y), label, fill=(140, 170, 210), font=small)
        d.text((x0 + label_w, y - 2), _fit(d, text or "-", font, room),
               fill=(240, 240, 235) if text else (110, 115, 125), font=font)
    return _png(img.quantize(colors=64, method=Image.Quantize.FASTOCTREE))


def _fit(d: ImageDraw.ImageDraw, text: str, font: Any, room: float) -> str:
    if d.textlength(text, font=font) <= room:
        return text
    while text and d.textlength(text + "…", font=font) > room:
        text = text[:-1]
    return text + "…"


@cache
def label_png(text: str) -> bytes:
    """A room name to lie on its floor."""
    font = _font(44)
    probe = ImageDraw.Draw(Image.new("L", (1, 1)))
    tw = int(probe.textlength(text, font=font)) + 24
    img = Image.new("RGBA", (tw, 64), (0, 0, 0, 0))
    ImageDraw.Draw(img).text((tw / 2, 32), text, fill=(255, 255, 250, 255), font=font, anchor="mm",
                              stroke_width=3, stroke_fill=(40, 45, 60, 255))
    return _png(img)
