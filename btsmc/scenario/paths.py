"""Dotted field paths into a scenario's mapping: `controller.params.k.phi`, `disturbances[0].end`.

The one way a scenario is changed by name: `Scenario.derive` and the sweep's cases use it.
"""

from __future__ import annotations

import re
from typing import Any

from btsmc import CHANNELS

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


def parse_path(key: str) -> list[str | int]:
    """`disturbances[0].magnitude` -> ['disturbances', 0, 'magnitude']; ValueError if malformed."""
    parts: list[str | int] = []
    pos = 0
    while pos < len(key):
        if parts and key[pos] == ".":
            pos += 1
        m = _TOKEN.match(key, pos)
        if m is None or (m.group(1) is not None and parts and key[pos - 1] != "."):
            raise ValueError(
                f"{key!r} is not a parameter path (like controller.params.k or disturbances[0].magnitude)"
            )
        parts.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
    if not parts or not isinstance(parts[0], str):
        raise ValueError(f"{key!r} is not a parameter path")
    return parts


def set_path(data: dict[str, Any], key: str, value: Any) -> None:
    """Set the scenario field at dotted `key` in the raw scenario mapping `data`.

    Missing mappings on the way are created. A per-channel controller parameter written as a
    plain number in the base (`k: 100`) becomes a mapping when one channel is set (`k.phi`)."""
    parts = parse_path(key)
    node: Any = data
    for i, part in enumerate(parts[:-1]):
        nxt = parts[i + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                size = len(node) if isinstance(node, list) else 0
                raise ValueError(f"{key}: the base has {size} entries there, no [{part}]")
            child = node[part]
        else:
            if not isinstance(node, dict):
                raise ValueError(f"{key}: {part!r} is not inside a mapping")
            child = node.get(part)
            if child is None:
                child = [] if isinstance(nxt, int) else {}
                node[part] = child
        if isinstance(nxt, str) and nxt in CHANNELS and isinstance(child, int | float):
            child = {c: child for c in CHANNELS}
            node[part] = child
        node = child
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ValueError(f"{key}: the base has no entry [{last}] there")
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise ValueError(f"{key}: the field above {last!r} is not a mapping")
        node[last] = value


def delete_path(data: dict[str, Any], key: str) -> None:
    """Remove the field at dotted `key` from `data` (nothing happens if it is not there)."""
    parts = parse_path(key)
    node: Any = data
    for part in parts[:-1]:
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                return
            node = node[part]
        else:
            if not isinstance(node, dict) or part not in node:
                return
            node = node[part]
    last = parts[-1]
    if isinstance(last, int):
        if isinstance(node, list) and last < len(node):
            del node[last]
    elif isinstance(node, dict):
        node.pop(last, None)
