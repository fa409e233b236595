"""Read a scenario's YAML safely, keeping the line of every field for error messages.

Only plain YAML is accepted: mappings, sequences, strings, numbers, booleans and null. Python
object tags and other tags, merge keys, duplicate keys, non-UTF-8 text, files over 1 MiB, more than
one document, nesting deeper than MAX_DEPTH and alias expansions past a node budget (the "billion
laughs") are refused with a `SourceError`.

Numbers follow YAML 1.2 as well as PyYAML's YAML 1.1: a plain (unquoted) `1e-4` or `1.0e6`, which
YAML 1.1 reads as a string, is read as the number a reader expects. A quoted '1e-4' stays a string.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from btsmc.errors import BtsmcError

MAX_FILE_BYTES = 1 << 20
MAX_NODES = 20_000
MAX_DEPTH = 64
"""mappings and lists nested deeper than this are refused (a scenario needs 4 levels)"""

_YAML12_NUMBER = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?")

Path_ = tuple[str | int, ...]

_SCALAR_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}
_MAP_TAG = "tag:yaml.org,2002:map"
_SEQ_TAG = "tag:yaml.org,2002:seq"


class SourceError(BtsmcError, ValueError):
    """A problem with the file itself, with the line (1-based) and dotted field where known."""

    def __init__(self, message: str, line: int | None = None, path: Path_ = ()) -> None:
        super().__init__(message)
        self.message = message
        self.line = line
        self.path = path


@dataclass
class YamlDocument:
    """The parsed data and the line of each field path."""

    data: Any
    lines: dict[Path_, int] = field(default_factory=dict)

    def line_of(self, path: Path_) -> int | None:
        """The line of the longest prefix of `path` that the file holds."""
        for n in range(len(path), -1, -1):
            line = self.lines.get(tuple(path[:n]))
            if line is not None:
                return line
        return None


class _Builder:
    def __init__(self) -> None:
        self.nodes = 0
        self.lines: dict[Path_, int] = {}
        self._constructor = yaml.SafeLoader("")

    def build(self, node: yaml.Node, path: Path_) -> Any:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise SourceError(
                f"the document expands to more than {MAX_NODES} nodes (an alias bomb?)",
                node.start_mark.line + 1,
                path,
            )
        self.lines.setdefault(path, node.start_mark.line + 1)
        if len(path) > MAX_DEPTH:
            raise SourceError(
                f"nested more than {MAX_DEPTH} levels deep", node.start_mark.line + 1, path[:1]
            )
        if isinstance(node, yaml.MappingNode):
            if node.tag != _MAP_TAG:
                raise SourceError(
                    f"unsupported YAML tag {node.tag!r}", node.start_mark.line + 1, path
                )
            out: dict[str, Any] = {}
            for key_node, value_node in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    raise SourceError(
                        "YAML merge keys ('<<') are not supported",
                        key_node.start_mark.line + 1,
                        path,
                    )
                if not isinstance(key_node, yaml.ScalarNode) or key_node.tag not in _SCALAR_TAGS:
                    raise SourceError(
                        "a mapping key must be a plain string", key_node.start_mark.line + 1, path
                    )
                key = str(key_node.value)
                if key in out:
                    raise SourceError(
                        f"duplicate key {key!r}", key_node.start_mark.line + 1, (*path, key)
                    )
                self.lines[(*path, key)] = key_node.start_mark.line + 1
                out[key] = self.build(value_node, (*path, key))
            return out
        if isinstance(node, yaml.SequenceNode):
            if node.tag != _SEQ_TAG:
                raise SourceError(
                    f"unsupported YAML tag {node.tag!r}", node.start_mark.line + 1, path
                )
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        assert isinstance(node, yaml.ScalarNode)
        if node.tag not in _SCALAR_TAGS:
            if node.tag.startswith("tag:yaml.org,2002:") and node.tag.endswith(
                ("timestamp", "binary")
            ):
                return str(node.value)
            raise SourceError(f"unsupported YAML tag {node.tag!r}", node.start_mark.line + 1, path)
        if (
            node.tag == "tag:yaml.org,2002:str"
            and node.style is None
            and _YAML12_NUMBER.fullmatch(node.value)
        ):
            return float(node.value)  # YAML 1.2: 1e-4, 1.0e6 (YAML 1.1 leaves them strings)
        return self._constructor.construct_object(node, deep=True)


def read_yaml(path: Path) -> YamlDocument:
    """Parse `path` into plain data with line numbers; raise SourceError for any problem."""
    if path.is_dir():
        raise SourceError("is a directory, not a scenario file")
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise SourceError("no such file") from None
    except OSError as exc:
        raise SourceError(f"cannot read the file ({exc.strerror})") from None
    if size > MAX_FILE_BYTES:
        raise SourceError(f"the file is {size} bytes, over the {MAX_FILE_BYTES}-byte limit")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SourceError(f"cannot read the file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise SourceError(
            f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})", line
        ) from None
    return parse_yaml(text)


def parse_yaml(text: str) -> YamlDocument:
    """Parse YAML text (one document) into plain data with line numbers."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except RecursionError:
        raise SourceError(f"not valid YAML: nested more than {MAX_DEPTH} levels deep") from None
    except yaml.composer.ComposerError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or ""
        if "another document" in problem:
            problem = "the file holds more than one document (expected a single document)"
        raise SourceError(f"not valid YAML: {problem}", mark.line + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SourceError(f"not valid YAML: {problem}", mark.line + 1 if mark else None) from None
    if node is None:
        raise SourceError("the file is empty")
    builder = _Builder()
    try:
        data = builder.build(node, ())
    except RecursionError:
        raise SourceError(f"nested more than {MAX_DEPTH} levels deep") from None
    return YamlDocument(data, builder.lines)
