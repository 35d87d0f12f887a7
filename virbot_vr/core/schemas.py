"""The JSON Schemas of the project's JSON formats (``schemas/*.schema.json``): an event, a CD
as ``--json`` prints it, a trajectory line, a scored GPSR episode. They are the formats'
documentation for programs in other languages; ``virbot check FILE`` and the tests validate
files and streams with them.
The only module that imports jsonschema."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from jsonschema import Draft202012Validator
from jsonschema.exceptions import best_match

from .errors import VirbotError
from .files import shipped_path

KINDS = ("event", "cd", "trajectory", "gpsr-episode")
"""The schemas there are: ``schemas/<kind>.schema.json``."""


@dataclass(frozen=True)
class Schema:
    """One format's schema, its validator built once."""

    kind: str

    @cached_property
    def validator(self) -> Draft202012Validator:
        path = shipped_path("schemas", f"{self.kind}.schema.json")
        try:
            schema = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise VirbotError("the schema file is missing", str(path)) from None
        Draft202012Validator.check_schema(schema)
        return Draft202012Validator(schema)

    def problem(self, obj: Any) -> str | None:
        """What is wrong with ``obj`` in one line (jsonschema's most telling error), or None."""
        error = best_match(self.validator.iter_errors(obj))
        if error is None:
            return None
        at = "/".join(str(p) for p in error.absolute_path)
        return f"{at}: {error.message}" if at else error.message


def schema(kind: str) -> Schema:
    """The schema of ``kind`` (one of :data:`KINDS`)."""
    if kind not in KINDS:
        raise ValueError(f"no schema {kind!r} (schemas: {', '.join(KINDS)})")
    return Schema(kind)
