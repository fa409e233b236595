"""The scenario format as a JSON Schema (Draft 2020-12), generated from the validation models.

`scenario_schema()` starts from pydantic's `model_json_schema` of `ScenarioSpec` and makes it a
document an editor can use on its own:

- `$schema` (the 2020-12 dialect) and `$id`, a title and a description at the root;
- a description, with its unit, on every property: the model's attribute docstring where it has
  one, else the text in `DESCRIPTIONS` below;
- pydantic's `discriminator` (an OpenAPI keyword, not JSON Schema) removed: the `oneOf` of
  references and disturbances already picks one branch by its `type` constant;
- `controller.type` is a built-in name, an entry-point name or `package.module:ClassName`
  (docs/controllers.md); `controller.params` is checked per built-in type with `if`/`then`
  against that controller's own parameters, a per-channel parameter accepting a number (all
  four channels) or a mapping naming some channels. A user controller's parameters are checked
  by btsmc itself when it loads the controller.

What a schema cannot say (a control period that is a whole multiple of the time step, a
disturbance window inside the run, a log rate at most the control rate, BTSMC's 2 beta a > lambda,
the model file) `btsmc validate` checks.
"""

from __future__ import annotations

import ast
import copy
import inspect
import itertools
import json
import re
import textwrap
import typing
from typing import Any

from pydantic import BaseModel

from btsmc import CHANNELS
from btsmc.controllers.params import Channels, ControllerParams

DIALECT = "https://json-schema.org/draft/2020-12/schema"
SCHEMA_ID = "urn:btsmc:scenario:1"
"""the schema's `$id`: a name for format version 1, not a download address"""

CONTROLLER_TYPE_PATTERN = r"^[A-Za-z0-9_.\-]+(:[A-Za-z_][A-Za-z0-9_.]*)?$"
"""a built-in or entry-point name, or `package.module:ClassName`"""

DESCRIPTIONS: dict[str, str] = {
    "ScenarioSpec.version": "the format version: 1",
    "ScenarioSpec.name": "the run's name: 1 to 100 letters, digits, '-' or '_' (it names the log files)",
    "ScenarioSpec.description": "free text, shown in reports",
    "ScenarioSpec.duration": "length of the run [s]",
    "ScenarioSpec.timestep": "physics time step [s]",
    "ScenarioSpec.control_period": "time between controller calls [s], a whole multiple of the time step; default: the time step",
    "ScenarioSpec.seed": "seed of the noise disturbances (0 to 2^63 - 1)",
    "ScenarioSpec.plant": "`mujoco` (rigid-body physics of the MJCF) or `analytic` (the paper's Eq. 12-13)",
    "ScenarioSpec.actuation": "`rotors` (the mixer and the rotor speed limits) or `ideal` ((u1..u4) act exactly)",
    "ScenarioSpec.model": "the MJCF file of the vehicle, relative to the scenario file; default: the bundled quadrotor",
    "ScenarioSpec.controller": "the controller and its parameters",
    "ScenarioSpec.initial_state": "where the run starts; anything left out is 0",
    "ScenarioSpec.disturbances": "physical pushes: body torques [N m] on phi, theta, psi, a world force [N] on z",
    "ScenarioSpec.log": "the MCAP log",
    "ControllerSpec.type": "a built-in controller, a name registered under the entry-point group `btsmc.controllers`, or `package.module:ClassName` (docs/controllers.md)",
    "ControllerSpec.params": "the controller's parameters; any left out keep their defaults",
    "References.phi": "roll reference [rad]",
    "References.theta": "pitch reference [rad]",
    "References.psi": "yaw reference [rad]",
    "References.z": "height reference [m]",
    "ScenarioSpec.references": "the reference of each channel, or a position path and psi",
    "PositionReferences.position": "the position path: hover, circle, figure8 or waypoints [m, s]",
    "PositionReferences.psi": "yaw reference [rad]",
    "PositionScenarioSpec.position_controller": "the position loop around the inner controller",
    "PositionControllerSpec.params": "the position loop's gains",
    "InitialStateSpec.phi": "roll [rad]",
    "InitialStateSpec.theta": "pitch [rad]",
    "InitialStateSpec.psi": "yaw [rad]",
    "InitialStateSpec.phi_rate": "roll rate [rad/s]",
    "InitialStateSpec.theta_rate": "pitch rate [rad/s]",
    "InitialStateSpec.psi_rate": "yaw rate [rad/s]",
    "InitialStateSpec.z": "height [m]",
    "InitialStateSpec.z_rate": "vertical speed [m/s]",
    "type": "the kind of signal",
    "value": "the value [rad, or m on z]",
    "start": "start time [s]",
    "from": "the value before `start` [rad, or m on z]",
    "amplitude": "amplitude [rad, or m on z]",
    "omega": "angular frequency [rad/s]",
    "phase": "phase [rad]",
    "offset": "offset [rad, or m on z]",
    "slope": "slope [rad/s, or m/s on z]",
    "channel": "the channel pushed: phi, theta, psi (body torque) or z (world force)",
    "end": "end time [s]; none: to the end of the run",
    "magnitude": "magnitude [N m on phi, theta, psi; N on z]",
    "std": "standard deviation per physics step [N m on phi, theta, psi; N on z]",
    "SineDist.amplitude": "amplitude [N m on phi, theta, psi; N on z]",
    "PulseDist.end": "end time [s]",
}
"""descriptions for a reader of scenario files: `Class.field` wins over the model's attribute
docstring, which wins over a bare `field` (every class)"""

_DOCS = r"(?:SPEC|SCENARIOS|ARCHITECTURE|STYLE)\.md"
# Citations of the documents named by _DOCS, which are not part of the project: a parenthesis
# naming one, a parenthesis naming a tracker issue, a bare name with its section mark.
_CITATION = re.compile(
    rf"\s*\((?:[^()]|\([^()]*\))*?{_DOCS}(?:[^()]|\([^()]*\))*\)"
    r"|\s*\([^()]*?issue \d+[^()]*\)"
    rf"|(?:[,;]|\s+(?:of|in|see))?\s*{_DOCS}(?:\s+(?:Part\s+)?[A-Z]?§?[\d.]+(?:\([a-z]\))?)?"
)


def scenario_schema() -> dict[str, Any]:
    """The scenario format's JSON Schema (Draft 2020-12), as a JSON-ready dict."""
    from btsmc.scenario import ScenarioSpec

    raw = ScenarioSpec.model_json_schema(by_alias=True, mode="validation")
    _strip(raw, "discriminator")
    classes = {cls.__name__: cls for cls in _reachable(ScenarioSpec)}
    defs: dict[str, Any] = raw.pop("$defs", {})
    for name, node in defs.items():
        if name in classes:
            _describe_properties(node, classes[name])
    _describe_properties(raw, ScenarioSpec)
    plant = raw["properties"].get("plant")
    if plant is not None:  # a registered name, checked at load: the registry's names
        from btsmc.plants import PLANTS

        plant["enum"] = list(PLANTS.names())
    if "ControllerSpec" in defs:
        defs.update(_controller_defs(defs["ControllerSpec"]))
    _add_position(raw, defs)
    raw.pop("title", None)
    raw.pop("description", None)
    return {
        "$schema": DIALECT,
        "$id": SCHEMA_ID,
        "title": "btsmc scenario",
        "description": (
            "A btsmc scenario file, format version 1 (docs/scenarios.md). What a schema cannot "
            "express (a control period that is a whole multiple of the time step, disturbance "
            "windows inside the run, a log rate at most the control rate, BTSMC's "
            "2 beta a > lambda, the model file, a user controller's parameters) "
            "`btsmc validate` checks."
        ),
        **raw,
        "$defs": defs,
    }


def _add_position(raw: dict[str, Any], defs: dict[str, Any]) -> None:
    """The position path's format (btsmc/scenario/position.py): `references` is either the four
    channels or `position` with `psi`, and `position_controller` asks for the latter."""
    from btsmc.scenario.position import PositionScenarioSpec

    pos = PositionScenarioSpec.model_json_schema(by_alias=True, mode="validation")
    _strip(pos, "discriminator")
    classes = {cls.__name__: cls for cls in _reachable(PositionScenarioSpec)}
    for name, node in pos.pop("$defs", {}).items():
        if name in defs:
            continue
        if name in classes:
            _describe_properties(node, classes[name])
        defs[name] = node
    _describe_properties(pos, PositionScenarioSpec)
    props = raw["properties"]
    props["position_controller"] = pos["properties"]["position_controller"]
    props["references"] = {
        "description": props["references"].get("description", ""),
        "anyOf": [{"$ref": "#/$defs/References"}, {"$ref": "#/$defs/PositionReferences"}],
    }
    raw["dependentSchemas"] = {
        "position_controller": {
            "properties": {"references": {"$ref": "#/$defs/PositionReferences"}}
        }
    }


def schema_text() -> str:
    """`scenario_schema()` as the JSON text `btsmc schema` prints (2-space indent, a final
    newline): the committed `scenario.schema.json` is exactly this."""
    return json.dumps(scenario_schema(), indent=2, ensure_ascii=False) + "\n"


# --- controllers -------------------------------------------------------------------------------


def _builtin_controllers() -> dict[str, type]:
    """The built-in controllers by name, in their registration order."""
    from btsmc.controllers import CONTROLLERS

    return {name: CONTROLLERS.get(name) for name in CONTROLLERS.names()}


def _controller_defs(spec: dict[str, Any]) -> dict[str, Any]:
    """`controller.type`'s choices and one `if`/`then` per built-in type; returns the params
    schemas to add to `$defs`."""
    builtins = _builtin_controllers()
    props = spec["properties"]
    props["type"] = {
        "title": "Type",
        "description": props.get("type", {}).get("description", ""),
        "type": "string",
        "anyOf": [
            {"enum": list(builtins), "description": "a built-in controller"},
            {
                "pattern": CONTROLLER_TYPE_PATTERN,
                "description": "an entry point in group btsmc.controllers, or "
                "package.module:ClassName",
            },
        ],
    }
    out: dict[str, Any] = {}
    branches = []
    for name, cls in builtins.items():
        key = cls.Params.__name__
        out[key] = params_schema(cls.Params)
        branches.append(
            {
                "if": {"properties": {"type": {"const": name}}, "required": ["type"]},
                "then": {"properties": {"params": {"$ref": f"#/$defs/{key}"}}},
            }
        )
    spec["allOf"] = branches
    return out


def params_schema(params_cls: type[ControllerParams]) -> dict[str, Any]:
    """The JSON Schema of one controller's `params`: its fields, every `$ref` inlined, each
    per-channel field a number (all channels) or a mapping naming some of phi, theta, psi, z."""
    raw = params_cls.model_json_schema(by_alias=True, mode="validation")
    _strip(raw, "discriminator")
    defs = raw.pop("$defs", {})
    schema = _inline(raw, defs)
    for name, field in params_cls.model_fields.items():
        key = field.alias or name
        node = schema["properties"].get(key)
        if node is None or not _is_channels(field.annotation):
            continue
        per_channel = {k: v for k, v in node["properties"]["phi"].items() if k != "title"}
        scalar = _without_null(per_channel)
        default = node.get("default")
        if isinstance(default, dict) and len({repr(default.get(c)) for c in CHANNELS}) == 1:
            default = default[CHANNELS[0]]
        new: dict[str, Any] = {
            "anyOf": [
                scalar,
                {
                    "type": "object",
                    "properties": {c: dict(per_channel) for c in CHANNELS},
                    "additionalProperties": False,
                    "description": "some channels; the others keep their defaults",
                },
            ]
        }
        if "default" in node:
            new["default"] = default
        schema["properties"][key] = new
    _describe_properties(schema, params_cls)
    schema["title"] = params_cls.__name__
    if params_cls.__doc__:
        schema["description"] = _clean(inspect.cleandoc(params_cls.__doc__))
    return schema


def _is_channels(annotation: Any) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, Channels)


def _without_null(node: dict[str, Any]) -> dict[str, Any]:
    """The schema without its `null` choice: a per-channel parameter written as one value must
    be a number (a `null` is allowed only per channel)."""
    choices = node.get("anyOf")
    if not choices:
        return node
    kept = [c for c in choices if c.get("type") != "null"]
    rest = {k: v for k, v in node.items() if k != "anyOf"}
    return {**rest, **kept[0]} if len(kept) == 1 else {**rest, "anyOf": kept}


# --- descriptions ------------------------------------------------------------------------------


def _describe_properties(node: dict[str, Any], cls: type[BaseModel]) -> None:
    """Give every property of `node` (the schema of `cls`) a description with its unit."""
    docs = attribute_docstrings(cls)
    by_alias = {(f.alias or n): n for n, f in cls.model_fields.items()}
    for key, prop in node.get("properties", {}).items():
        name = by_alias.get(key, key)
        text = DESCRIPTIONS.get(f"{cls.__name__}.{key}") or docs.get(name) or DESCRIPTIONS.get(key)
        for base in cls.__mro__[1:]:
            if text:
                break
            text = DESCRIPTIONS.get(f"{base.__name__}.{key}")
        if text:
            prop["description"] = _clean(text)
    if cls.__doc__ and "description" in node:
        node["description"] = _clean(inspect.cleandoc(cls.__doc__))


def attribute_docstrings(cls: type) -> dict[str, str]:
    """The string literal under each annotated attribute of `cls` and its bases (the docstring
    convention the models use), by attribute name; the class's own win over its bases'."""
    out: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if klass.__module__ in ("builtins", "typing") or klass.__module__.startswith("pydantic"):
            continue
        try:
            source = textwrap.dedent(inspect.getsource(klass))
        except (OSError, TypeError):
            continue
        body = ast.parse(source).body[0]
        if not isinstance(body, ast.ClassDef):
            continue
        items = body.body
        for here, after in itertools.pairwise(items):
            if (
                isinstance(here, ast.AnnAssign)
                and isinstance(here.target, ast.Name)
                and isinstance(after, ast.Expr)
                and isinstance(after.value, ast.Constant)
                and isinstance(after.value.value, str)
            ):
                out[here.target.id] = " ".join(inspect.cleandoc(after.value.value).split())
    return out


def _clean(text: str) -> str:
    """`text` without citations of documents that are not part of the project."""
    return " ".join(_CITATION.sub("", text).split())


# --- schema plumbing ---------------------------------------------------------------------------


def _reachable(cls: type[BaseModel]) -> list[type[BaseModel]]:
    """`cls` and every model its fields' annotations name, recursively."""
    seen: list[type[BaseModel]] = []
    todo: list[Any] = [cls]
    while todo:
        item = todo.pop()
        if isinstance(item, type) and issubclass(item, BaseModel):
            if item in seen:
                continue
            seen.append(item)
            todo.extend(f.annotation for f in item.model_fields.values())
        else:
            todo.extend(typing.get_args(item))
    return seen


def _strip(node: Any, keyword: str) -> None:
    """Remove `keyword` from every schema object under `node`, in place."""
    if isinstance(node, dict):
        node.pop(keyword, None)
        for value in node.values():
            _strip(value, keyword)
    elif isinstance(node, list):
        for value in node:
            _strip(value, keyword)


def _inline(node: Any, defs: dict[str, Any]) -> Any:
    """`node` with each local `$ref` replaced by a copy of its definition (the models have no
    recursive types); sibling keywords of the `$ref` are kept."""
    if isinstance(node, list):
        return [_inline(v, defs) for v in node]
    if not isinstance(node, dict):
        return node
    out = {k: _inline(v, defs) for k, v in node.items() if k != "$ref"}
    ref = node.get("$ref")
    if isinstance(ref, str) and ref.startswith("#/$defs/"):
        target = _inline(copy.deepcopy(defs[ref.removeprefix("#/$defs/")]), defs)
        return {**target, **out}
    return out
