"""File names the commands write: only letters, digits, '_', '.' and '-'.

A controller named `package.module:ClassName`, a swept parameter such as `vehicle.mass_scale` or
`disturbances[0].magnitude`, goes into log and figure names; every other character becomes '-'
(a ':' is not allowed in a Windows file name and is read as a drive or a URL scheme elsewhere).
"""

from __future__ import annotations

import re

_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]")


def safe_name(text: str) -> str:
    """`text` with every character other than a letter, a digit, '_', '.' or '-' as '-'."""
    return _UNSAFE.sub("-", text)
