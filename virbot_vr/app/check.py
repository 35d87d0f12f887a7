"""``virbot check``: load every data file the project ships and report each mistake as
file:line, without stopping at the first one."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..core.errors import VirbotError
from ..core.files import data_path, display

if TYPE_CHECKING:
    from ..house.scene import Scene
    from ..language.understanding import Language
    from ..mind.rulebase import RuleBase


class _Shared:
    """What several data files are read against, built once per check: the house's language
    (every script) and each scene (its stories). Each is built when a file first needs it;
    one that cannot be built is that mistake for every file that needs it."""

    def __init__(self) -> None:
        self._languages: dict[str, Language | VirbotError] = {}
        self._scenes: dict[Path, Scene | VirbotError] = {}

    def language(self, scene: str = "kitchen") -> Language:
        """A bundled scene's language (the kitchen's: the one every shared script is read with)."""
        language = self._languages.get(scene)
        if language is None:
            from ..language.understanding import load_language

            try:
                language = load_language(scene)
            except VirbotError as e:
                language = e
            self._languages[scene] = language
        if isinstance(language, VirbotError):
            raise language
        return language

    def scene_of(self, name_or_path: str) -> Scene:
        """A scene by its name under scenes/ or its folder, as --scene gives it."""
        from ..house.loader import scene_file

        return self.scene(scene_file(name_or_path))

    def scene(self, path: Path) -> Scene:
        scene = self._scenes.get(path)
        if scene is None:
            from ..house.loader import load_scene

            try:
                scene = load_scene(path)
            except VirbotError as e:
                scene = e
            self._scenes[path] = scene
        if isinstance(scene, VirbotError):
            raise scene
        return scene


def _language(path: Path, shared: _Shared) -> object:
    from ..core.vocabulary import load_vocabulary
    from ..language.lexicon import load_lexicon

    if path.parent.name != "scenes":  # a scene's own lexicon, read with its vocabulary
        return load_lexicon(load_vocabulary(path.parent / "vocabulary.toml"), path)
    # the lexicon every scene shares, read with each vocabulary that has no lexicon of its own
    for vocabulary in sorted(path.parent.glob("*/vocabulary.toml")):
        if not (vocabulary.parent / "lexicon.toml").is_file():
            load_lexicon(load_vocabulary(vocabulary), path)
    return None


def _vocabulary(path: Path, shared: _Shared) -> object:
    from ..core.vocabulary import load_vocabulary

    return load_vocabulary(path)


def _script(path: Path, shared: _Shared) -> object:
    from ..mind.scripts import load_script

    return load_script(path, shared.language())


def _rules(path: Path, shared: _Shared) -> object:
    from ..mind.rulebase import RuleBase

    return RuleBase([path])


def _planner_rules(path: Path, shared: _Shared) -> object:
    return _planner_rule_base([path])


def _planner_rule_base(files: list[Path]) -> RuleBase:
    """The planner's rule files with stand-ins for the functions the planner gives them."""
    from ..mind.planner import RULE_FUNCTIONS
    from ..mind.rulebase import RuleBase

    return RuleBase(files, {name: (lambda *args: "no-path") for name in RULE_FUNCTIONS})


def _scene(path: Path, shared: _Shared) -> object:
    """The scene, and the scripts it names read with its own words."""
    from ..mind.scripts import load_scripts

    scene = shared.scene(path)
    bundled = path.parent.parent == data_path("scenes")
    language = shared.language(path.parent.name if bundled else str(path.parent.resolve()))  # a folder of its own
    return load_scripts(language, names=scene.scripts, named_by=scene.source)


def _story(path: Path, shared: _Shared) -> object:
    from ..house.usersim import load_story

    return load_story(path, shared.scene(path.parent.parent / "scene.toml"))


def _trajectory(path: Path, shared: _Shared) -> object:
    from ..house.trajectory import load_trajectory

    return load_trajectory(path)


# (glob under the project, loader): every loader raises VirbotError for a mistake.
CHECKS: list[tuple[str, Callable[[Path, _Shared], object]]] = [
    ("scenes/*/vocabulary.toml", _vocabulary),
    ("scenes/lexicon.toml", _language),
    ("scenes/*/lexicon.toml", _language),
    ("scenes/*/scene.toml", _scene),
    ("scenes/*/stories/*.toml", _story),
    ("scenes/*/trajectories/*.jsonl", _trajectory),
    ("scripts_cd/*.cd", _script),
    ("fusion/*.clp", _rules),
    ("rules/*.clp", _planner_rules),
]


def _together(root: Path, shared: _Shared) -> None:
    """What only the files together can show: a script's ``next`` names another script, and
    the rule files define every template the code asserts and reads."""
    from ..mind.fusion import TEMPLATES as FUSION
    from ..mind.planner import TEMPLATES as PLANNER
    from ..mind.rulebase import RuleBase
    from ..mind.scripts import load_scripts

    load_scripts(shared.language())
    RuleBase(sorted(root.glob("fusion/*.clp"))).require(FUSION)
    _planner_rule_base(sorted(root.glob("rules/*.clp"))).require(PLANNER)


def check_all() -> tuple[list[str], int]:
    """(one line per problem, number of files checked)."""
    problems: list[str] = []
    checked = 0
    root = data_path()
    shared = _Shared()
    for pattern, load in CHECKS:
        for path in sorted(root.glob(pattern)):
            checked += 1
            try:
                load(path, shared)
            except VirbotError as e:
                problems.append(str(e))
    if not checked:
        problems.append(f"{root}: no data files here (scenes/, fusion/, rules/, scripts_cd/)")
    elif not problems:
        try:
            _together(root, shared)
        except VirbotError as e:
            problems.append(str(e))
    return list(dict.fromkeys(problems)), checked  # a broken lexicon breaks every file read with it: once


# -- a user's own files, named on the command line

def _events(path: Path, shared: _Shared) -> object:
    """An events file: each line one event of the event schema, times never decreasing."""
    import json

    from ..core.files import read_text
    from ..core.schemas import schema

    event = schema("event")
    where = display(path)
    last = 0.0
    for n, text in enumerate(read_text(path).splitlines(), 1):
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as e:
            raise VirbotError(f"not JSON: {e.msg}", where, n) from None
        problem = event.problem(obj)
        if problem:
            raise VirbotError(f"not an event (schemas/event.schema.json): {problem}", where, n)
        if obj["t"] < last:
            raise VirbotError(f"time runs backwards: t = {obj['t']} after t = {last}", where, n)
        last = obj["t"]
    return None


def _jsonl(path: Path, shared: _Shared) -> object:
    """A trajectory (its header says so) or else an events file."""
    with open(path, "rb") as f:
        first = f.readline()  # the header alone: the reader then reads the file once
    return (_trajectory if b'"virbot-trajectory"' in first else _events)(path, shared)


def _csv(path: Path, shared: _Shared, scene: str) -> object:
    """A VR logger's pose CSV, read as `virbot import-csv` reads it (for the scene's first
    person: who wore the headset changes nothing about the file)."""
    from ..house.trajectory import import_csv

    people = shared.scene_of(scene).people
    if not people:
        raise VirbotError(f"the {scene} scene has nobody to wear a headset: --scene names one that has", display(path))
    return import_csv(path, next(iter(people)), scene)


def _toml(path: Path, shared: _Shared) -> object:
    """A scene, vocabulary or lexicon by its name; any other TOML file is a story."""
    if path.name == "scene.toml":
        return _scene(path, shared)
    if path.name == "vocabulary.toml":
        return _vocabulary(path, shared)
    if path.name == "lexicon.toml":
        return _language(path, shared)
    from ..house.usersim import load_story

    return load_story(path)


def _clp(path: Path, shared: _Shared) -> object:
    """A rule file: fusion's when it lives in a fusion/ folder, else the planner's."""
    return (_rules if path.parent.name == "fusion" else _planner_rules)(path, shared)


def _session_file(path: Path, shared: _Shared, scene: str) -> object:
    """A session file (`virbot session FILE`): every line a turn of the scene."""
    from ..core.files import read_text
    from .dialogue import parse_turn

    house = shared.scene_of(scene)
    for n, text in enumerate(read_text(path).splitlines(), 1):
        parse_turn(text, n, house, display(path))
    return None


def check_files(paths: list[Path], scene: str = "kitchen") -> tuple[list[str], int]:
    """(one line per problem, number of files checked) for files a user names, each judged
    by its kind: by suffix, a scene folder, and a .jsonl file by its first line."""
    problems: list[str] = []
    shared = _Shared()
    for path in paths:
        try:
            if path.is_dir():
                if not (path / "scene.toml").is_file():
                    raise VirbotError("a folder is checked as a scene: it has no scene.toml", display(path))
                _scene(path / "scene.toml", shared)
            elif not path.is_file():
                raise VirbotError("no such file", display(path))
            elif path.suffix == ".jsonl":
                _jsonl(path, shared)
            elif path.suffix == ".csv":
                _csv(path, shared, scene)
            elif path.suffix == ".toml":
                _toml(path, shared)
            elif path.suffix == ".cd":
                _script(path, shared)
            elif path.suffix == ".clp":
                _clp(path, shared)
            else:
                _session_file(path, shared, scene)
        except VirbotError as e:
            problems.append(str(e))
    return problems, len(paths)
