"""The wheel carries the project's data: scenes/, fusion/, rules/, scripts_cd/ and schemas/
stay at the repository's top level (where researchers edit them) and are copied into the built package as
``virbot_vr/data/<folder>``; :mod:`virbot_vr.core.files` looks there first. An editable install
copies nothing: the package then finds the folders beside it, in the checkout. Everything else
about the build is in pyproject.toml."""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

DATA_FOLDERS = ("scenes", "fusion", "rules", "scripts_cd", "schemas")
"""The top-level folders the package reads (its data root), shipped under virbot_vr/data/."""

_SKIP = shutil.ignore_patterns(".*", "__pycache__", "*.pyc", "*~")  # editor and cache litter


class BuildWithData(build_py):
    """build_py that also copies the data folders into the package it builds."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        here = Path(__file__).resolve().parent
        target = Path(self.build_lib) / "virbot_vr" / "data"
        for folder in DATA_FOLDERS:
            if not (here / folder).is_dir():
                raise SystemExit(f"setup.py: the data folder {folder}/ is missing from {here}")
            shutil.rmtree(target / folder, ignore_errors=True)
            shutil.copytree(here / folder, target / folder, ignore=_SKIP)

    def get_outputs(self, include_bytecode: bool = True) -> list[str]:
        target = Path(self.build_lib) / "virbot_vr" / "data"
        data = [str(p) for p in sorted(target.rglob("*")) if p.is_file()] if target.is_dir() else []
        return [*super().get_outputs(include_bytecode), *data]


setup(cmdclass={"build_py": BuildWithData})
