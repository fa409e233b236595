"""A pydantic validation error as the one line a user reads: the dotted field and what is wrong.

`describe_error` turns pydantic's error record into (field path, message) in the words of the
file format (docs/scenarios.md); `dotted` writes a field path as `references.phi.type` or
`disturbances[2].start`. Shared by the scenario and sweep loaders.
"""

from __future__ import annotations

import difflib
import types
import typing
from collections.abc import Iterable, Sequence
from typing import Any

from btsmc.scenario.spec import DISTURBANCE_TYPES, REFERENCE_TYPES


def describe_error(err: dict[str, Any], data: Any) -> tuple[list[str | int], str]:
    """A pydantic error as (field path without union tags, message)."""
    path: list[str | int] = []
    node = data
    for part in err["loc"]:
        if isinstance(node, dict) and part not in node and node.get("type") == part:
            continue  # the tag pydantic inserts for a discriminated union
        if node is not None and not isinstance(node, dict | list):
            break  # the file gave a plain value that the model expanded (`k: 5` to channels)
        path.append("from" if part == "from_" else part)
        node = (
            node.get(part)
            if isinstance(node, dict)
            else (
                node[part]
                if isinstance(node, list) and isinstance(part, int) and part < len(node)
                else None
            )
        )
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    if kind == "union_tag_invalid" and path[:2] == ["references", "position"]:
        from btsmc.trajectories.spec import PATH_TYPES

        return [*path, "type"], (
            f"unknown path type {ctx.get('tag')!r} (expected one of: {', '.join(PATH_TYPES)})"
        )
    if kind == "union_tag_invalid":
        expected = REFERENCE_TYPES if "references" in path else DISTURBANCE_TYPES
        what = "reference" if "references" in path else "disturbance"
        return [*path, "type"], (
            f"unknown {what} type {ctx.get('tag')!r} (expected one of: {', '.join(expected)})"
        )
    if kind == "union_tag_not_found":
        return [*path, "type"], "missing required key 'type'"
    if kind == "missing":
        return path, f"missing required key {path[-1]!r}" if path else "missing required key"
    if kind == "extra_forbidden":
        return path, f"unknown key {path[-1]!r} (not part of the format; a typo?)"
    if kind == "literal_error":
        return path, f"{value!r} is not one of: {ctx.get('expected')}"
    if kind == "finite_number":
        return path, f"must be a finite number, not {value!r}"
    if kind == "float_type" and isinstance(value, int) and not isinstance(value, bool):
        return path, f"the whole number {short(value)} is too large for a float"
    if kind == "is_instance_of" and ctx.get("class"):
        return path, f"{short(value)} is not a valid {ctx['class']}"
    if kind in ("float_type", "int_type", "string_type", "bool_type"):
        want = {
            "float_type": "a number",
            "int_type": "a whole number",
            "string_type": "a string",
            "bool_type": "true or false",
        }[kind]
        return path, f"must be {want}, not {type_name(value)} {short(value)}"
    if kind == "model_type" and str(ctx.get("class_name", "")).startswith("Channels"):
        return path, (
            "must be a number (all channels) or a mapping of channels (phi, theta, psi, z), "
            f"not {type_name(value)} {short(value)}"
        )
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return path, f"must be a mapping, not {type_name(value)} {short(value)}"
    if kind == "list_type":
        return path, f"must be a list, not {type_name(value)} {short(value)}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {
            "greater_than": "> ",
            "greater_than_equal": ">= ",
            "less_than": "< ",
            "less_than_equal": "<= ",
        }[kind]
        bound = next(iter(ctx.values()))
        return path, f"must be {op}{bound}, not {value!r}"
    if kind == "string_pattern_mismatch":
        return path, (
            f"{value!r} must be 1 to 100 letters, digits, '-' or '_' (it names the log files)"
        )
    if kind == "enum":
        return path, f"{value!r} is not one of: {ctx.get('expected')}"
    msg = err["msg"]
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    return path, msg


def closest(name: str, choices: Iterable[str]) -> str | None:
    """The choice `name` is most likely a typo of (difflib's ratio at least 0.6), or None."""
    found = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return found[0] if found else None


def model_keys(model: Any, path: Sequence[str | int], data: Any) -> list[str]:
    """The keys (aliases where set) the pydantic `model` allows at `path` of `data`, following
    nested models, lists and tagged unions (by the data's `type`); empty where unknown."""
    node: Any = model
    for part in path:
        if isinstance(part, int):
            data = data[part] if isinstance(data, list) and part < len(data) else None
            node = _item_type(node)
            node = _pick(node, data)
            continue
        fields = getattr(node, "model_fields", None)
        if not fields:
            return []
        by_key = {info.alias or name: info for name, info in fields.items()}
        info = by_key.get(str(part))
        if info is None:
            return []
        data = data.get(part) if isinstance(data, dict) else None
        node = _pick(info.annotation, data)
    fields = getattr(_pick(node, data), "model_fields", None) or {}
    return [info.alias or name for name, info in fields.items()]


def _options(kind: Any) -> list[Any]:
    """The types a (possibly Annotated, Optional or union) annotation stands for."""
    if typing.get_origin(kind) is typing.Annotated:
        return _options(typing.get_args(kind)[0])
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        return [o for a in typing.get_args(kind) for o in _options(a)]
    return [kind]


def _item_type(kind: Any) -> Any:
    for option in _options(kind):
        if typing.get_origin(option) is list:
            return typing.get_args(option)[0]
    return None


def _pick(kind: Any, data: Any) -> Any:
    """The model among `kind`'s options that `data` is (by its `type` tag when there are many)."""
    models = [o for o in _options(kind) if hasattr(o, "model_fields")]
    if len(models) <= 1:
        return models[0] if models else kind
    tag = data.get("type") if isinstance(data, dict) else None
    for m in models:
        field = m.model_fields.get("type")
        if field is not None and tag in typing.get_args(field.annotation):
            return m
    return None


def missing_beside_unknown(
    errors: Sequence[dict[str, Any]], data: Any
) -> tuple[list[str | int], str] | None:
    """A missing required key and an unknown key beside it that is its likely typo, as
    (the unknown key's field path, the missing key's name); None when there is no such pair."""
    missing = [e["loc"] for e in errors if e["type"] == "missing" and e["loc"]]
    unknown = [e for e in errors if e["type"] == "extra_forbidden" and e["loc"]]
    for loc in missing:
        beside = {str(e["loc"][-1]): e for e in unknown if e["loc"][:-1] == loc[:-1]}
        match = closest(str(loc[-1]), beside)
        if match is not None:
            path, _ = describe_error(beside[match], data)  # without the union tags
            return path, str(loc[-1])
    return None


def type_name(value: Any) -> str:
    return {
        bool: "a boolean",
        str: "the string",
        int: "the number",
        float: "the number",
        list: "a list",
        dict: "a mapping",
        type(None): "null",
    }.get(type(value), type(value).__name__)


def short(value: Any) -> str:
    if isinstance(value, list | dict):
        return ""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def dotted(path: list[str | int]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out
