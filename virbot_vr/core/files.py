"""Where the project's data lives, and reading it with errors that name file and line.

Scenes, lexicons, CLIPS rules and CD scripts are files a researcher edits; this module is the
one place that knows where they are. The data root, the folder holding scenes/, fusion/,
rules/ and scripts_cd/, is the first of:

1. ``$VIRBOT_HOME``, when set (a researcher's own copy of the data);
2. ``virbot_vr/data/``, the copy a built wheel carries (setup.py puts it there), so an
   installed ``virbot`` finds its scenes wherever it runs;
3. the folder above the package: the checkout, where the folders live at the top level (an
   editable install, or a run from the source tree).
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .errors import VirbotError

_PACKAGE = Path(__file__).resolve().parents[1]
_BUNDLED = _PACKAGE / "data"
_CHECKOUT = _PACKAGE.parent


def finite_number(v: object) -> bool:
    """A number a data file may hold: an int or a float, finite, not a bool (a TOML or JSON
    integer of hundreds of digits is too large for a float, so not finite either)."""
    try:
        return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
    except OverflowError:
        return False


def project_root() -> Path:
    """The data root: the folder holding scenes/, fusion/, rules/ and scripts_cd/ (the rule
    in the module's docstring)."""
    home = os.environ.get("VIRBOT_HOME")
    if home is not None:
        return Path(home)
    return _BUNDLED if (_BUNDLED / "scenes").is_dir() else _CHECKOUT


def shipped_path(*parts: str) -> Path:
    """A file the package itself ships, whatever the data root (the formats' JSON Schemas,
    which a researcher's own VIRBOT_HOME copy of scenes and rules need not hold)."""
    return (_BUNDLED if (_BUNDLED / parts[0]).exists() else _CHECKOUT).joinpath(*parts)


def png_path(text: str) -> Path:
    """An argparse type: where a picture or plot goes (a .png file: PNG is what the project
    writes). Here, apart from the image code, so that parsing a command line stays cheap."""
    import argparse

    if not text.lower().endswith(".png"):
        raise argparse.ArgumentTypeError(f"the picture is a PNG: name a .png file, not {text!r}")
    return Path(text)


def data_path(*parts: str) -> Path:
    """A path inside the project's data folders, e.g. ``data_path("scenes", "kitchen")``."""
    return project_root().joinpath(*parts)


def scene_dir(scene: str = "kitchen") -> Path:
    """The folder of a named scene; an unknown scene is a user error, and so is a name that
    is a path (data files name scenes: ``scene = "../../etc"`` must not reach outside)."""
    if not is_plain_name(scene):
        raise VirbotError(f"a scene is named by its folder under scenes/, not a path: {scene!r}")
    path = data_path("scenes", scene)
    if not path.is_dir():
        if not data_path("scenes").is_dir():
            raise VirbotError(f"no scenes/ folder in {project_root()} (VIRBOT_HOME names the folder that holds it)")
        known = sorted(p.name for p in data_path("scenes").iterdir() if p.is_dir())
        raise VirbotError(f"unknown scene {scene!r} (known: {', '.join(known)})")
    return path


def is_plain_name(name: object) -> bool:
    """A file or folder name with no path in it: not empty, no separator, not hidden, not
    ``..``."""
    return (isinstance(name, str) and bool(name.strip()) and not name.startswith(".")
            and "/" not in name and "\\" not in name and "\0" not in name)


def confined(name: str, folders: Sequence[Path], hint: str = "") -> Path:
    """The file a data file names (``name``, relative to the first of ``folders``, the data
    file's own folder, or to the others in turn where it is there), refused unless it lies
    inside one of ``folders`` once links are followed: a data file is input from anyone, and
    ``"../../../etc/passwd"``, an absolute path or a link out must not make us read what it
    names. The one rule for every path a data file holds."""
    if "\0" in name or not name.strip():
        raise VirbotError(f"{name!r} is not a file name")
    roots = [f.resolve() for f in folders]
    path = Path(name)
    candidates = [path] if path.is_absolute() else [root / path for root in roots]
    chosen = next((c for c in candidates if c.exists()), candidates[0])
    try:
        real = chosen.resolve()
    except (OSError, RuntimeError) as e:  # a symlink loop
        raise VirbotError(f"{name}: {getattr(e, 'strerror', None) or e}") from None
    if not any(real.is_relative_to(root) for root in roots):
        allowed = " or ".join(str(r) for r in roots)
        raise VirbotError(f"{name!r} lies outside {allowed}" + (f" ({hint})" if hint else ""))
    return real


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


MAX_TOML_DEPTH = 32
"""The deepest a TOML file may nest arrays and inline tables: the project's files nest three
or four deep; tomllib recurses once per level and, about 600 deep, dies with a RecursionError
of thousands of lines, so the depth is checked first, by line."""

_TOML_AT = re.compile(r"\(at line (\d+), column (\d+)\)")


def load_toml(path: Path) -> tuple[dict[str, Any], list[str]]:
    """The parsed TOML file and its lines (for :func:`line_of`); syntax errors as file:line."""
    text = read_text(path)
    deep = _too_deep(text)
    if deep is not None:
        raise VirbotError(f"arrays or inline tables nested more than {MAX_TOML_DEPTH} deep", display(path), deep)
    try:
        return tomllib.loads(text), text.splitlines()
    except RecursionError:  # deep nesting _too_deep cannot see (it is a scan, not a parser)
        raise VirbotError("TOML nested too deep", display(path)) from None
    except ValueError as e:  # TOMLDecodeError, or an integer of over 4,300 digits
        if not isinstance(e, tomllib.TOMLDecodeError):
            raise VirbotError("a number of more than 4300 digits", display(path)) from None
        m = _TOML_AT.search(str(e))
        msg = _TOML_AT.sub("", str(e)).strip()
        line, col = (int(m.group(1)), int(m.group(2))) if m else (None, None)
        raise VirbotError(f"TOML syntax: {msg}", display(path), line, col) from None


def _too_deep(text: str) -> int | None:
    """The line where arrays and inline tables nest past :data:`MAX_TOML_DEPTH`, or None: a
    scan that skips strings, comments and table headers (``[a]``, ``[[a]]``)."""
    depth, line, i, n = 0, 1, 0, len(text)
    at_start = True  # only whitespace since the line began
    while i < n:
        c = text[i]
        if c == "\n":
            line, at_start = line + 1, True
            i += 1
            continue
        if c in " \t\r":
            i += 1
            continue
        if c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if c in "\"'":
            quote = text[i: i + 3] if text[i: i + 3] in ('"""', "'''") else c
            j = i + len(quote)
            while j < n and not text.startswith(quote, j):
                if c == '"' and text[j] == "\\":
                    j += 1
                elif len(quote) == 1 and text[j] == "\n":
                    break  # an unterminated string: tomllib names it
                j += 1
            line += text.count("\n", i, j)
            i, at_start = j + len(quote), False
            continue
        if c == "[" and at_start and depth == 0:  # a table header: its brackets are no nesting
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        at_start = False
        if c in "[{":
            depth += 1
            if depth > MAX_TOML_DEPTH:
                return line
        elif c in "]}":
            depth = max(0, depth - 1)
        i += 1
    return None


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
