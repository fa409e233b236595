"""Check a scenario file against the format's JSON Schema (`btsmc schema --check`).

Uses the `jsonschema` package (Draft 2020-12). Each file gets at most one line,
`file:line: field: message`, for the most relevant problem: inside a reference or a
disturbance, the problem of the branch its `type` picks.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from btsmc.errors import one_line
from btsmc.schema import scenario_schema


def check_file(path: Path, schema: dict[str, Any] | None = None) -> list[str]:
    """Problems of the scenario file at `path` against the schema, as one-line messages
    (`file:line: field: message`); empty when the file matches. Uses `jsonschema`."""
    import jsonschema

    from btsmc.yaml_source import SourceError, read_yaml

    try:
        doc = read_yaml(path)
    except SourceError as exc:
        where = f"{path}:{exc.line}" if exc.line is not None else str(path)
        return [one_line(f"{where}: {exc.message}")]
    validator = jsonschema.Draft202012Validator(schema or scenario_schema())
    error = jsonschema.exceptions.best_match(validator.iter_errors(doc.data))
    if error is None:
        return []
    error = _narrow(error)
    where = tuple(error.absolute_path)
    message = error.message
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        extra = sorted(set(error.instance) - set(error.schema.get("properties", {})), key=str)
        if len(extra) == 1:  # name the key itself, on its own line
            where = (*where, extra[0])
    kinds = [
        e.validator_value
        for e in error.context or ()
        if e.validator == "const" and list(e.relative_path) == ["type"]
    ]
    if error.validator == "oneOf":  # a reference or a disturbance no branch takes
        if not isinstance(error.instance, dict):
            message = f"must be a mapping with a `type`, not {error.instance!r}"
        elif "type" not in error.instance:
            message = "missing required key 'type'"
        elif kinds:
            where = (*where, "type")
            choices = ", ".join(sorted(map(str, kinds)))
            message = f"{error.instance['type']!r} is not one of: {choices}"
    line = doc.line_of(where)
    field = ".".join(str(p) for p in where) or "(top level)"
    message = message if len(message) <= 160 else message[:157] + "..."
    return [
        one_line(f"{path}:{line}: {field}: {message}" if line else f"{path}: {field}: {message}")
    ]


def _narrow(error: Any) -> Any:
    """For a `oneOf` of typed branches (references, disturbances), the error inside the branch
    the file's `type` picks, rather than "is not valid under any of the given schemas"."""
    import jsonschema

    while error.validator in ("oneOf", "anyOf") and error.context:
        branches: dict[Any, list[Any]] = {}
        for sub in error.context:
            branches.setdefault(sub.relative_schema_path[0], []).append(sub)
        picked = [
            errs
            for errs in branches.values()
            if not any(e.validator == "const" and list(e.relative_path) == ["type"] for e in errs)
        ]
        if len(picked) != 1:
            break
        error = jsonschema.exceptions.best_match(picked[0])
    return error
