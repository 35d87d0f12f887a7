"""The one exception type for user mistakes (bad files, bad input, bad command lines).

The CLI prints it as one line, ``file:line:column: message``, and exits with status 2.
Bugs are not VirbotErrors: they still raise with a traceback.
"""

from __future__ import annotations


class VirbotError(Exception):
    """A mistake in something the user gave us, located as precisely as we know."""

    def __init__(self, message: str, source: str | None = None, line: int | None = None,
                 column: int | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.source = source
        self.line = line
        self.column = column

    def located(self, source: str, line_offset: int = 0) -> VirbotError:
        """The same error, placed in a file (for text parsed out of a larger file)."""
        line = None if self.line is None else self.line + line_offset
        return VirbotError(self.message, source, line, self.column)

    def __str__(self) -> str:
        where = [str(p) for p in (self.source, self.line, self.column) if p is not None]
        return f"{':'.join(where)}: {self.message}" if where else self.message
