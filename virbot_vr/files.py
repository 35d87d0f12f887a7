"""Where the project's data lives, and reading it with errors that name file and line.

Scenes, lexicons, CLIPS rules and CD scripts are files a researcher edits; this module is the
one place that knows where they are (``VIRBOT_HOME`` overrides the checkout they ship in).
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any

from .errors import VirbotError

_PROJECT = Path(__file__).resolve().parent.parent


def finite_number(v: object) -> bool:
    """A number a data file may hold: an int or a float, finite, not a bool (a TOML or JSON
    integer of hundreds of digits is too large for a float, so not finite either)."""
    try:
        return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    except OverflowError:
        return False


def project_root() -> Path:
    """The folder holding scenes/, fusion/, rules/ and scripts_cd/."""
    return Path(os.environ.get("VIRBOT_HOME", _PROJECT))


def data_path(*parts: str) -> Path:
    """A path inside the project's data folders, e.g. ``data_path("scenes", "kitchen")``."""
    return project_root().joinpath(*parts)


def scene_dir(scene: str = "kitchen") -> Path:
    """The folder of a named scene; an unknown scene is a user error."""
    path = data_path("scenes", scene)
    if not path.is_dir():
        known = sorted(p.name for p in data_path("scenes").iterdir() if p.is_dir())
        raise VirbotError(f"unknown scene {scene!r} (known: {', '.join(known)})")
    return path


def display(path: Path) -> str:
    """A path as error messages show it: relative to the project when inside it."""
    try:
        return str(path.resolve().relative_to(project_root().resolve()))
    except (ValueError, OSError, RuntimeError):  # outside the project; a symlink loop
        return str(path)


def read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise VirbotError("no such file", display(path)) from None
    except UnicodeDecodeError as e:
        raise VirbotError(f"not UTF-8 text ({e.reason})", display(path)) from None
    except OSError as e:
        raise VirbotError(e.strerror or str(e), display(path)) from None


_TOML_AT = re.compile(r"\(at line (\d+), column (\d+)\)")


def load_toml(path: Path) -> tuple[dict[str, Any], list[str]]:
    """The parsed TOML file and its lines (for :func:`line_of`); syntax errors as file:line."""
    text = read_text(path)
    try:
        return tomllib.loads(text), text.splitlines()
    except ValueError as e:  # TOMLDecodeError, or an integer of over 4,300 digits
        if not isinstance(e, tomllib.TOMLDecodeError):
            raise VirbotError("a number of more than 4300 digits", display(path)) from None
        m = _TOML_AT.search(str(e))
        msg = _TOML_AT.sub("", str(e)).strip()
        line, col = (int(m.group(1)), int(m.group(2))) if m else (None, None)
        raise VirbotError(f"TOML syntax: {msg}", display(path), line, col) from None


def line_of(lines: list[str], key: str, section: str | None = None) -> int | None:
    """The line that defines ``key`` (inside ``[section]`` when given): tomllib keeps no
    positions, so semantic errors find their line this way."""
    in_section = section is None
    key_re = re.compile(rf"^\s*\"?{re.escape(key)}\"?\s*=")
    head_re = re.compile(r"^\s*\[+\s*([^\]]+?)\s*\]+")
    for i, text in enumerate(lines, 1):
        head = head_re.match(text)
        if head:
            name = head.group(1)
            if section is not None:
                in_section = name == section or name.startswith(section + ".")
            if name.split(".")[-1] == key and in_section:
                return i
            continue
        if in_section and key_re.match(text):
            return i
    return None
