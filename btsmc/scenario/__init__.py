"""Scenario files (format version 1, docs/scenarios.md): the format, loading, the loaded scenario.

- `spec`: the format as pydantic models;
- `load`: read, validate completely, resolve (`load_scenario`, `ScenarioError`);
- `core`: `Scenario`, what a run needs from a file, and `Scenario.derive` to change it;
- `describe`, `paths`: validation errors in the format's words, dotted field paths.
"""

from btsmc.errors import STRICT, one_line
from btsmc.scenario.core import Scenario
from btsmc.scenario.describe import describe_error, dotted, type_name
from btsmc.scenario.load import (
    MAX_STEPS,
    TIME_TOLERANCE,
    ScenarioError,
    load_scenario,
    log_dir_problem,
    scenario_from_document,
    validate_params,
)
from btsmc.scenario.paths import delete_path, parse_path, set_path
from btsmc.scenario.spec import (
    DISTURBANCE_TYPES,
    REFERENCE_TYPES,
    ConstantRef,
    ControllerSpec,
    InitialStateSpec,
    LogSpec,
    NoiseDist,
    PulseDist,
    RampRef,
    References,
    ScenarioSpec,
    SineDist,
    SineRef,
    StepDist,
    StepRef,
)

__all__ = [
    "DISTURBANCE_TYPES",
    "MAX_STEPS",
    "REFERENCE_TYPES",
    "STRICT",
    "TIME_TOLERANCE",
    "ConstantRef",
    "ControllerSpec",
    "InitialStateSpec",
    "LogSpec",
    "NoiseDist",
    "PulseDist",
    "RampRef",
    "References",
    "Scenario",
    "ScenarioError",
    "ScenarioSpec",
    "SineDist",
    "SineRef",
    "StepDist",
    "StepRef",
    "delete_path",
    "describe_error",
    "dotted",
    "load_scenario",
    "log_dir_problem",
    "one_line",
    "parse_path",
    "scenario_from_document",
    "set_path",
    "type_name",
    "validate_params",
]
