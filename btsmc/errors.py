"""One error family for the whole package, mapped to the command line's exit statuses.

- `InputError` (exit 2): bad input found before any physics runs. Its `str()` is the one line the
  CLI prints: `file:line: field: what is wrong`.
- `RunError` (exit 3): a run that started and could not go on (a non-finite state, a MuJoCo
  fault). Its log is closed up to the failing step.

`STRICT` is the one pydantic configuration every file format is validated with: unknown keys are
errors, no type coercion, no NaN or infinity, immutable once validated.
"""

from __future__ import annotations

from pydantic import ConfigDict

STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)
"""pydantic config of every validated format (scenario, sweep, controller parameters)"""


class BtsmcError(Exception):
    """Base of the errors this package raises on purpose."""

    exit_code = 1


class InputError(BtsmcError, ValueError):
    """Bad input: the file, the line (when known), the dotted field and what is wrong."""

    exit_code = 2

    def __init__(self, file: str, message: str, line: int | None = None, field: str = "") -> None:
        self.file = file
        self.line = line
        self.field = field
        self.message = message
        where = f"{file}:{line}" if line is not None else file
        text = f"{where}: {field}: {message}" if field else f"{where}: {message}"
        super().__init__(one_line(text))


class RunError(BtsmcError, RuntimeError):
    """A run that started and could not go on; the CLI exits 3 with its one-line reason."""

    exit_code = 3


def one_line(text: str) -> str:
    """`text` with every unprintable character (a newline in a quoted key, say) escaped, so
    that the error stays one line on any terminal."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
