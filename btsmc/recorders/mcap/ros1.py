"""Fixed-size ROS 1 messages for the numeric channels: the message definition and its layout.

The numeric topics of a log (/quad/tracking, /quad/diagnostics, /quad/body) are ROS 1
messages (MCAP message encoding `ros1`, schema encoding `ros1msg`), which Foxglove and Lichtblick
decode natively. Each one is a `std_msgs/Header` followed by float64 and bool fields, grouped in
nested sub-messages, so a plot path reads `/quad/tracking.phi.reference`. Every field has a fixed
size, so the ROS 1 wire format of a message is one `struct` record: little-endian, no padding,
the Header's empty `frame_id` as a zero length (wiki.ros.org/msg, "Serialization"). That is what
makes logging every control step affordable (float64 values round-trip exactly, and packing 40
of them costs about a microsecond, where JSON text costs about one microsecond per number).
tests/unit/test_mcap_log.py decodes these messages with the mcap library's own ROS 1 decoder
(mcap-ros1-support) to hold the layout to the standard.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

HEADER_FORMAT = "IIII"
"""std_msgs/Header as written here: seq, stamp.sec, stamp.nsec, len(frame_id) = 0"""

_HEADER_DEFINITION = "uint32 seq\ntime stamp\nstring frame_id\n"
_SEPARATOR = "=" * 80

_TYPES = {"float64": "d", "bool": "?"}

Group = tuple[str, tuple[tuple[str, str], ...]]
"""(sub-message field name or '' for top-level fields, ((field, primitive type), ...))"""


@dataclass(frozen=True)
class Ros1Message:
    """A flat-in-memory ROS 1 message: a Header, then groups of primitive fields.

    Args:
        name: the schema name, `package/Type` (e.g. 'btsmc/Tracking').
        groups: in wire order; a group with a name becomes a nested sub-message of type
            `package/<Type><Group>` unless `group_types` names a shared type for it.
    """

    name: str
    groups: tuple[Group, ...]
    group_types: tuple[tuple[str, str], ...] = ()

    @property
    def field_paths(self) -> tuple[str, ...]:
        """Dotted paths of the primitive fields in wire order, e.g. 'phi.reference'."""
        return tuple(
            f"{group}.{field}" if group else field
            for group, fields in self.groups
            for field, _ in fields
        )

    @property
    def struct_format(self) -> str:
        codes = "".join(_TYPES[kind] for _, fields in self.groups for _, kind in fields)
        return "<" + HEADER_FORMAT + codes

    def packer(self) -> struct.Struct:
        """A compiled `struct` whose pack(seq, sec, nsec, 0, *values) is one encoded message."""
        return struct.Struct(self.struct_format)

    def _type_of(self, group: str) -> str:
        shared = dict(self.group_types)
        if group in shared:
            return shared[group]
        package, base = self.name.split("/")
        return f"{package}/{base}{group[:1].upper()}{group[1:]}"

    def definition(self) -> str:
        """The `ros1msg` schema text: the root definition, then each dependency after a separator."""
        root = ["std_msgs/Header header"]
        deps: dict[str, str] = {}
        for group, fields in self.groups:
            if not group:
                root.extend(f"{kind} {field}" for field, kind in fields)
                continue
            type_name = self._type_of(group)
            root.append(f"{type_name} {group}")
            body = "".join(f"{kind} {field}\n" for field, kind in fields)
            if deps.setdefault(type_name, body) != body:
                raise ValueError(f"{type_name} is given two different field lists")
        parts = ["\n".join(root) + "\n"]
        parts.append(f"{_SEPARATOR}\nMSG: std_msgs/Header\n{_HEADER_DEFINITION}")
        parts.extend(f"{_SEPARATOR}\nMSG: {name}\n{body}" for name, body in deps.items())
        return "".join(parts)


# --- reading the definition back (reader.py, stream.py) ------------------------------------------

_READ_TYPES = {
    "float64": "d",
    "float32": "f",
    "bool": "?",
    "int8": "b",
    "uint8": "B",
    "int16": "h",
    "uint16": "H",
    "int32": "i",
    "uint32": "I",
    "int64": "q",
    "uint64": "Q",
    "time": "II",
    "duration": "ii",
    "string": "I",
}


def parse_definition(text: str) -> tuple[str, tuple[str, ...]]:
    """A fixed-size ROS 1 definition as (struct format, dotted field paths), strings taken empty.

    Handles what this package writes: primitives, `time`, nested messages, and empty strings
    (a `string` reads as its 4-byte length, named '<path>.__len'). Raises ValueError for arrays.
    """
    blocks = text.split(_SEPARATOR)
    root_lines = blocks[0].splitlines()
    types: dict[str, list[tuple[str, str]]] = {}
    for block in blocks[1:]:
        lines = [ln.strip() for ln in block.strip().splitlines()]
        name = lines[0].removeprefix("MSG:").strip()
        types[name] = _fields(lines[1:])
        types.setdefault(name.split("/")[-1], types[name])
    fmt: list[str] = []
    paths: list[str] = []

    def walk(fields: list[tuple[str, str]], prefix: str) -> None:
        for kind, field in fields:
            path = f"{prefix}{field}"
            if kind in _READ_TYPES:
                code = _READ_TYPES[kind]
                fmt.append(code)
                if kind == "time" or kind == "duration":
                    paths.extend((f"{path}.sec", f"{path}.nsec"))
                elif kind == "string":
                    paths.append(f"{path}.__len")
                else:
                    paths.append(path)
            elif kind in types:
                walk(types[kind], f"{path}.")
            else:
                raise ValueError(f"unsupported ROS 1 field type {kind!r}")

    walk(_fields(root_lines), "")
    return "<" + "".join(fmt), tuple(paths)


def _fields(lines: list[str]) -> list[tuple[str, str]]:
    out = []
    for raw in lines:
        line = raw.split("#", 1)[0].strip()
        if not line or "=" in line:
            continue
        kind, name = line.split()[:2]
        if "[" in kind:
            raise ValueError(f"arrays are not supported: {line!r}")
        if kind == "Header":
            kind = "std_msgs/Header"
        out.append((kind, name))
    return out
