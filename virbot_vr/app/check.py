"""``virbot check``: load every data file the project ships and report each mistake as
file:line, without stopping at the first one."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..core.errors import VirbotError
from ..core.files import data_path


def _language(path: Path) -> object:
    from ..core.vocabulary import load_vocabulary
    from ..language.lexicon import load_lexicon

    return load_lexicon(load_vocabulary(path.parent / "vocabulary.toml"), path)


def _vocabulary(path: Path) -> object:
    from ..core.vocabulary import load_vocabulary

    return load_vocabulary(path)


def _script(path: Path) -> object:
    from ..language.understanding import load_language
    from ..mind.scripts import load_script

    return load_script(path, load_language())


def _rules(path: Path) -> object:
    from ..mind.rulebase import RuleBase

    return RuleBase([path])


def _planner_rules(path: Path) -> object:
    return _planner_rule_base([path])


def _planner_rule_base(files: list[Path]) -> object:
    """The planner's rule files with stand-ins for the functions the planner gives them."""
    from ..mind.planner import RULE_FUNCTIONS
    from ..mind.rulebase import RuleBase

    return RuleBase(files, {name: (lambda *args: "no-path") for name in RULE_FUNCTIONS})


def _scene(path: Path) -> object:
    from ..house.loader import load_scene

    return load_scene(path)


def _story(path: Path) -> object:
    from ..house.loader import load_scene
    from ..house.usersim import load_story

    return load_story(path, load_scene(path.parent.parent / "scene.toml"))


def _trajectory(path: Path) -> object:
    from ..house.trajectory import load_trajectory

    return load_trajectory(path)


# (glob under the project, loader): every loader raises VirbotError for a mistake.
CHECKS: list[tuple[str, Callable[[Path], object]]] = [
    ("scenes/*/vocabulary.toml", _vocabulary),
    ("scenes/*/lexicon.toml", _language),
    ("scenes/*/scene.toml", _scene),
    ("scenes/*/stories/*.toml", _story),
    ("scenes/*/trajectories/*.jsonl", _trajectory),
    ("scripts_cd/*.cd", _script),
    ("fusion/*.clp", _rules),
    ("rules/*.clp", _planner_rules),
]


def _together(root: Path) -> None:
    """What only the files together can show: a script's ``next`` names another script, and
    the rule files define every template the code asserts and reads."""
    from ..language.understanding import load_language
    from ..mind.fusion import TEMPLATES as FUSION
    from ..mind.planner import TEMPLATES as PLANNER
    from ..mind.rulebase import RuleBase
    from ..mind.scripts import load_scripts

    load_scripts(load_language())
    RuleBase(sorted(root.glob("fusion/*.clp"))).require(FUSION)
    _planner_rule_base(sorted(root.glob("rules/*.clp"))).require(PLANNER)  # type: ignore[attr-defined]


def check_all() -> tuple[list[str], int]:
    """(one line per problem, number of files checked)."""
    problems: list[str] = []
    checked = 0
    root = data_path()
    for pattern, load in CHECKS:
        for path in sorted(root.glob(pattern)):
            checked += 1
            try:
                load(path)
            except VirbotError as e:
                problems.append(str(e))
    if not checked:
        problems.append(f"{root}: no data files here (scenes/, fusion/, rules/, scripts_cd/)")
    elif not problems:
        try:
            _together(root)
        except VirbotError as e:
            problems.append(str(e))
    return list(dict.fromkeys(problems)), checked  # a broken lexicon breaks every file read with it: once
