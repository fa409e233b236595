"""Loading a scenario file: read the YAML, validate it completely, resolve what it names.

A scenario is validated as a whole when it loads (types, ranges, units, unknown keys, the
controller's own parameters, the model file) before any physics runs. Every problem becomes a
`ScenarioError` whose `str()` is the one line the CLI prints:

    scenarios/bad.yaml:12: references.phi.type: unknown reference type 'sin' (expected one of: ...)
"""

from __future__ import annotations

import math
import os
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from btsmc.controllers.params import ControllerParams
from btsmc.errors import InputError
from btsmc.plants.integrators import integrator_problem
from btsmc.registry import CONTROLLERS, PLANTS, UnknownName
from btsmc.scenario.core import Scenario
from btsmc.scenario.describe import (
    closest,
    describe_error,
    dotted,
    missing_beside_unknown,
    model_keys,
    type_name,
)
from btsmc.scenario.position import OUTER_CHANNELS, PositionScenarioSpec, flies_a_path
from btsmc.scenario.spec import ConstantRef, RampRef, ScenarioSpec, SineRef, StepRef
from btsmc.wind.spec import check_wind
from btsmc.yaml_source import SourceError, YamlDocument, read_yaml

MAX_STEPS = 1_000_000_000
TIME_TOLERANCE = 1e-9


class ScenarioError(InputError):
    """Bad input in a scenario file: the file, the line (when known), the dotted field and what
    is wrong (exit 2)."""


def _raise_validation(
    file: str, doc: YamlDocument, exc: ValidationError, prefix: tuple = (), model: Any = None
) -> None:
    errors = exc.errors(include_url=False)
    data = _walk(doc.data, prefix)
    typo = missing_beside_unknown(errors, data)
    if typo is not None:  # `duraton: 20`: name the typo, at its line, and the key it misses
        unknown, missing = typo
        full = [*prefix, *unknown]
        line = doc.line_of(tuple(full))
        where = f" (line {line})" if line is not None else ""
        message = (
            f"{unknown[-1]!r}{where} is not a key; did you mean {missing!r}, which is missing?"
        )
        raise ScenarioError(file, message, line, dotted(full)) from None
    path, message = describe_error(errors[0], data)
    if errors[0]["type"] == "extra_forbidden" and path:  # `timestap`: the key it stands for
        keys = model_keys(model or ScenarioSpec, path[:-1], data)
        match = closest(str(path[-1]), keys)
        if match is not None:
            message = f"unknown key {path[-1]!r} (not part of the format; did you mean {match!r}?)"
    full = [*prefix, *path]
    raise ScenarioError(file, message, doc.line_of(tuple(full)), dotted(full)) from None


def _walk(data: Any, path: tuple) -> Any:
    for part in path:
        data = data[part]
    return data


def load_scenario(path: Path | str) -> Scenario:
    """Read, validate and resolve the scenario at `path`; raise ScenarioError on bad input."""
    path = Path(path)
    file = str(path)
    try:
        doc = read_yaml(path)
    except SourceError as exc:
        field = dotted(list(exc.path)) if exc.path else ""
        raise ScenarioError(file, exc.message, exc.line, field) from None
    return scenario_from_document(doc, file, path, path.read_text(encoding="utf-8"))


def scenario_from_document(doc: YamlDocument, file: str, path: Path | None, text: str) -> Scenario:
    """Validate parsed YAML as a scenario (the part of `load_scenario` after parsing)."""
    data = doc.data
    if not isinstance(data, dict):
        raise ScenarioError(file, f"a scenario must be a mapping of keys, not {type_name(data)}", 1)
    spec_cls: type[ScenarioSpec] = ScenarioSpec
    if flies_a_path(data):  # references.position: its own format (btsmc/position/spec.py)
        _check_path_channels(file, doc, data)
        spec_cls = PositionScenarioSpec
    try:
        spec = spec_cls.model_validate(data)
    except ValidationError as exc:
        _raise_validation(file, doc, exc, model=spec_cls)
    _check_registered(file, doc, "plant", spec.plant, PLANTS.names())
    # the controller and its own parameters
    from btsmc.controllers import resolve_controller

    try:
        params_cls = resolve_controller(spec.controller.type).Params
    except UnknownName as exc:
        _check_registered(file, doc, "controller.type", exc.name, exc.choices)
        raise
    except (KeyError, ImportError, TypeError, AttributeError) as exc:
        message = exc.args[0] if exc.args else type(exc).__name__
        line = doc.line_of(("controller", "type"))
        raise ScenarioError(file, str(message), line, "controller.type") from None
    params = validate_params(params_cls, spec.controller.params, file, doc)
    _check_timing(file, doc, spec)
    _check_angles(file, doc, spec)
    _check_sensing(file, doc, spec)
    _check_integrator(file, doc, spec)
    scenario = Scenario(spec, path, text, params, data)
    _check_model(file, doc, scenario)
    _check_path(file, doc, scenario)
    if spec.controller.type not in CONTROLLERS:  # a user controller: its first call, once
        from btsmc.controllers.discovery import probe

        try:
            probe(spec.controller.type, params, scenario.model_path, scenario.control_period_s)
        except TypeError as exc:
            line = doc.line_of(("controller", "type"))
            raise ScenarioError(file, str(exc), line, "controller.type") from None
    return scenario


def validate_params(
    params_cls: type[ControllerParams],
    raw: dict[str, Any],
    file: str,
    doc: YamlDocument | None = None,
) -> ControllerParams:
    """The controller's parameters from the file's `controller.params`, or a ScenarioError.

    A field typed by an Enum takes the enum's value as written in YAML (strict validation alone
    would accept only an Enum instance, which a file cannot hold)."""
    doc = doc if doc is not None else YamlDocument({"controller": {"params": raw}})
    data = dict(raw)
    for name, info in params_cls.model_fields.items():
        name = info.alias or name
        kind, value = info.annotation, data.get(name)
        if isinstance(kind, type) and issubclass(kind, Enum) and isinstance(value, str):
            choices = [str(m.value) for m in kind]
            if value not in choices:
                field = ("controller", "params", name)
                raise ScenarioError(
                    file,
                    f"{value!r} is not one of: {', '.join(repr(c) for c in choices)}",
                    doc.line_of(field),
                    dotted(list(field)),
                )
            data[name] = kind(value)
    try:
        return params_cls.model_validate(data)
    except ValidationError as exc:
        _raise_validation(file, doc, exc, ("controller", "params"), params_cls)
    raise AssertionError("unreachable")


def log_dir_problem(path: Path) -> str | None:
    """Why logs cannot be written under `path` (an existing file in the way, a parent that is
    not a directory, no write permission), or None. Nothing is created."""
    if path.exists():
        if not path.is_dir():
            return f"{str(path)!r} exists and is not a directory"
        return None if os.access(path, os.W_OK | os.X_OK) else f"{str(path)!r} is not writable"
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                return f"{str(parent)!r}, on the way to {str(path)!r}, is not a directory"
            if not os.access(parent, os.W_OK | os.X_OK):
                return f"{str(path)!r} cannot be created: {str(parent)!r} is not writable"
            return None
    return None


Scenario.from_document = staticmethod(scenario_from_document)  # what Scenario.derive validates with


def _check_path_channels(file: str, doc: YamlDocument, data: dict) -> None:
    """A file with `references.position` gives no phi, theta or z reference (the position loop
    sets them): bad input, naming the first one given."""
    refs = data.get("references")
    if not isinstance(refs, dict):
        return
    if "position" not in refs:  # position_controller without a path to fly
        field = ("position_controller",)
        raise ScenarioError(
            file,
            "needs references.position (a path for the position loop to fly)",
            doc.line_of(field),
            dotted(list(field)),
        )
    for c in OUTER_CHANNELS:
        if c in refs:
            field = ("references", c)
            raise ScenarioError(
                file,
                "not allowed with references.position (the position loop sets phi, theta "
                "and z; give only psi beside the path)",
                doc.line_of(field),
                dotted(list(field)),
            )


def _check_path(file: str, doc: YamlDocument, scenario: Scenario) -> None:
    """The position path is planned when the file loads: a planner that fails, or a path that is
    not finite, is bad input."""
    if not flies_a_path(doc.data):
        return
    field = ("references", "position")
    try:
        path = scenario.position_path
        finite = path is not None and bool(np.isfinite(path.row).all())
        finite = finite and bool(np.isfinite(path.coeffs).all())  # type: ignore[union-attr]
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ScenarioError(
            file, f"the path cannot be planned: {message}", doc.line_of(field), dotted(list(field))
        ) from None
    if not finite:
        raise ScenarioError(
            file,
            "the path is not finite (its numbers are too large)",
            doc.line_of(field),
            dotted(list(field)),
        )


def _check_timing(file: str, doc: YamlDocument, spec: ScenarioSpec) -> None:
    def fail(field: tuple, message: str) -> None:
        raise ScenarioError(file, message, doc.line_of(field), dotted(list(field)))

    if spec.timestep > spec.duration:
        fail(
            ("timestep",),
            f"the time step ({spec.timestep} s) is longer than the run ({spec.duration} s)",
        )
    if spec.duration / spec.timestep > MAX_STEPS:
        fail(
            ("timestep",),
            f"{spec.duration / spec.timestep:.3g} steps is over the limit of {MAX_STEPS}",
        )
    period = spec.control_period
    if period is not None:
        ratio = period / spec.timestep
        if ratio < 1 - TIME_TOLERANCE or abs(ratio - round(ratio)) > 1e-6 * max(1.0, ratio):
            fail(
                ("control_period",),
                (
                    f"must be a whole multiple of the time step {spec.timestep} s, not {period} s"
                    f" ({ratio:.6g} steps)"
                ),
            )
    if spec.log.dir is not None:
        problem = log_dir_problem(Path(file).parent / spec.log.dir)
        if problem:
            fail(("log", "dir"), problem)
    control_rate = 1.0 / (period or spec.timestep)
    explicit = (
        "rate" in spec.log.model_fields_set
    )  # left out: the default, capped at the control rate
    rate = spec.log.rate
    if explicit and rate is not None and rate > control_rate * (1 + TIME_TOLERANCE):
        fail(
            ("log", "rate"),
            f"{spec.log.rate} Hz is faster than the control rate {control_rate:g} Hz",
        )
    outer = getattr(spec, "position_controller", None)
    if (
        outer is not None
        and outer.rate is not None
        and outer.rate > control_rate * (1 + TIME_TOLERANCE)
    ):
        fail(
            ("position_controller", "rate"),
            f"{outer.rate} Hz is faster than the control rate {control_rate:g} Hz",
        )
    for i, d in enumerate(spec.disturbances):
        if d.start >= spec.duration:
            fail(
                ("disturbances", i, "start"),
                f"starts at {d.start} s, after the run ends ({spec.duration} s)",
            )
        if d.end is not None and d.end <= d.start:
            fail(("disturbances", i, "end"), f"end ({d.end}) must come after start ({d.start})")
    check_wind(spec.wind, spec.duration, fail)


def _check_sensing(file: str, doc: YamlDocument, spec: ScenarioSpec) -> None:
    """The sensors' rates, latency and what the estimator needs (btsmc/sensing/checks.py)."""
    from btsmc.sensing.checks import sensing_problem

    problem = sensing_problem(spec)
    if problem is not None:
        field, message = problem
        line = doc.line_of(field)
        if line is None and len(field) > 1:  # a sensor left out: the line of its block
            line = doc.line_of(field[:-1])
        raise ScenarioError(file, message, line, dotted(list(field)))


def _check_integrator(file: str, doc: YamlDocument, spec: ScenarioSpec) -> None:
    """`integrator:` must be a scheme of the scenario's plant (btsmc/plants/integrators.py)."""
    problem = integrator_problem(spec.plant, spec.integrator)
    if problem is not None:
        raise ScenarioError(file, problem, doc.line_of(("integrator",)), "integrator")


def _angles(spec: ScenarioSpec) -> list[tuple[tuple, float]]:
    """(field path, |angle| [rad]) of every attitude value the file sets: the references' step
    values and `from`, constants, a sine's peak |offset| + |amplitude|, a ramp's offset, and
    the initial angles."""
    out: list[tuple[tuple, float]] = []
    for c in ("phi", "theta", "psi"):
        ref = getattr(spec.references, c, None)  # None: set by the position loop
        at = ("references", c)
        if isinstance(ref, StepRef):
            out += [((*at, "value"), abs(ref.value)), ((*at, "from"), abs(ref.from_))]
        elif isinstance(ref, ConstantRef):
            out.append(((*at, "value"), abs(ref.value)))
        elif isinstance(ref, SineRef):
            out.append(((*at, "amplitude"), abs(ref.offset) + abs(ref.amplitude)))
        elif isinstance(ref, RampRef):
            out.append(((*at, "offset"), abs(ref.offset)))
        out.append((("initial_state", c), abs(getattr(spec.initial_state, c))))
    return out


def _check_angles(file: str, doc: YamlDocument, spec: ScenarioSpec) -> None:
    """An attitude value past the flight envelope's `limits.attitude_error` would lose the
    vehicle at once (btsmc/envelope.py): bad input, with the value in radians and degrees."""
    limit = spec.limits.attitude_error
    if limit is None:
        return
    for field, value in _angles(spec):
        if value > limit:
            raise ScenarioError(
                file,
                f"{value:g} rad ({math.degrees(value):.0f}°): angles are in radians; this is past "
                f"limits.attitude_error ({limit:g} rad, {math.degrees(limit):.0f}°)",
                doc.line_of(field),
                dotted(list(field)),
            )


def _check_model(file: str, doc: YamlDocument, scenario: Scenario) -> None:
    if scenario.spec.model is None:
        return
    path = scenario.model_path
    line = doc.line_of(("model",))
    if path.is_dir():
        raise ScenarioError(file, f"model {str(path)!r} is a directory, not a file", line, "model")
    if not path.is_file():
        raise ScenarioError(file, f"model file {str(path)!r} does not exist", line, "model")
    from btsmc.vehicle import load_model, vehicle_from_model

    try:
        model = load_model(path)
        vehicle_from_model(model, path)
    except (ValueError, KeyError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ScenarioError(file, f"MuJoCo rejects {path.name}: {first}", line, "model") from None


def _check_registered(
    file: str, doc: YamlDocument, field: str, name: str, choices: tuple[str, ...]
) -> None:
    if name not in choices:
        listed = ", ".join(repr(c) for c in choices)
        line = doc.line_of(tuple(field.split(".")))
        raise ScenarioError(file, f"{name!r} is not one of: {listed}", line, field)
