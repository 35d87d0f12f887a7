"""PNG files from RGB arrays, with the standard library only (deterministic bytes)."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

from .errors import VirbotError


def png_bytes(rgb: np.ndarray) -> bytes:
    """An 8-bit RGB PNG of an ``height x width x 3`` uint8 array."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def save_png(rgb: np.ndarray, path: Path) -> None:
    """Write the picture, making its folder; a path that cannot be written is a user error."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(png_bytes(np.ascontiguousarray(rgb, dtype=np.uint8)))
    except OSError as e:
        raise VirbotError(f"cannot write the picture: {e.strerror or e}", str(path)) from None
