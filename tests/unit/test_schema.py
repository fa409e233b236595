"""`btsmc schema`: the scenario format's JSON Schema (Draft 2020-12) from the validation models.

Checked with the `jsonschema` package: the schema is a valid 2020-12 document, every bundled
scenario matches it, the bad-input corpus is rejected except where the fault is one a schema
cannot express, and the committed `scenario.schema.json` is what `btsmc schema` prints.
"""

from __future__ import annotations

from pathlib import Path

import jsonschema
import pytest
import yaml

from btsmc.cli.main import main
from btsmc.scenario import ScenarioError, load_scenario
from btsmc.schema import DIALECT, scenario_schema, schema_text
from btsmc.schema_check import check_file
from tests.helpers import BAD_SCENARIOS, ROOT

EXAMPLES = sorted(p for p in (ROOT / "examples").glob("**/*.yaml") if "sweep" not in p.name)
BUNDLED = sorted((ROOT / "scenarios").glob("*.yaml")) + EXAMPLES
BAD = BAD_SCENARIOS

SCHEMA_CANNOT_TELL = {
    "attitude_in_degrees.yaml": "compared with limits.attitude_error",
    "initial_angle_in_degrees.yaml": "compared with limits.attitude_error",
    "btsmc_finite_time_condition.yaml": "2 beta a > lambda relates three parameters",
    "control_period_not_multiple.yaml": "a whole multiple of another field",
    "control_period_shorter.yaml": "compared with another field",
    "disturbance_after_end.yaml": "compared with the duration",
    "disturbance_end_before_start.yaml": "compared with another field",
    "huge_integer.yaml": "a number too large for a float is still a JSON number",
    "inf_duration.yaml": "JSON has no infinity: a schema cannot name it",
    "nan_value.yaml": "JSON has no NaN: a schema cannot name it",
    "overflow_duration.yaml": "a number too large for a float is still a JSON number",
    "log_dir_is_file.yaml": "the file system",
    "log_dir_under_file.yaml": "the file system",
    "log_rate_too_fast.yaml": "compared with the control rate",
    "model_is_directory.yaml": "the file system",
    "model_missing.yaml": "the file system",
    "model_not_a_quadrotor.yaml": "the model file's content",
    "model_rejected.yaml": "the model file's content",
    "timestep_longer_than_run.yaml": "compared with the duration",
    "too_many_steps.yaml": "a ratio of two fields",
    "unknown_controller.yaml": "any name may be an installed plug-in",
    "position_times_not_increasing.yaml": "an order among a list's items",
    "sensors_rate_above_control.yaml": "compared with the control rate",
    "sensors_latency_fraction.yaml": "a whole multiple of another field",
    "estimator_needs_imu.yaml": "the estimator's type against the sensors given",
    "estimator_needs_heading.yaml": "the estimator's type against the sensors given",
    "estimator_without_sensors.yaml": "the estimator's type against the sensors given",
    "ekf_needs_imu.yaml": "the estimator's type against the sensors given",
    "ekf_zero_noise.yaml": "a default taken from another block's field",
    "ekf_key_under_complementary.yaml": "a key against the estimator's type",
    "sensors_with_position_path.yaml": "one block against another",
    "wind_gust_after_end.yaml": "compared with the duration",
    "integrator_euler_on_mujoco.yaml": "the integrator against the plant",
    "integrator_implicitfast_on_analytic.yaml": "the integrator against the plant",
}


@pytest.fixture(scope="module")
def schema() -> dict:
    return scenario_schema()


def test_the_schema_is_a_valid_draft_2020_12_document(schema: dict) -> None:
    assert schema["$schema"] == DIALECT
    assert schema["$id"]
    jsonschema.Draft202012Validator.check_schema(schema)
    assert jsonschema.validators.validator_for(schema) is jsonschema.Draft202012Validator


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.name)
def test_every_bundled_scenario_matches(
    path: Path, schema: dict, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.syspath_prepend(str(path.parent))  # an example's own controller package
    load_scenario(path)  # the loader accepts it
    assert check_file(path, schema) == []


@pytest.mark.parametrize("path", sorted(BAD.glob("*.yaml")), ids=lambda p: p.name)
def test_the_bad_input_corpus_is_rejected_where_a_schema_can_tell(path: Path, schema: dict) -> None:
    if path.name == "cases.yaml":
        pytest.skip("the corpus's index, not a scenario")
    problems = check_file(path, schema)
    if path.name in SCHEMA_CANNOT_TELL:
        assert problems == [], "the schema now rejects it: remove it from SCHEMA_CANNOT_TELL"
    else:
        assert len(problems) == 1, f"the schema accepts {path.name}: tighten it or list it"
        assert problems[0].startswith(str(path))


def test_the_committed_schema_file_is_current() -> None:
    committed = (ROOT / "scenario.schema.json").read_text(encoding="utf-8")
    assert committed == schema_text(), (
        "scenario.schema.json is stale: regenerate it with `btsmc schema -o scenario.schema.json`"
    )


def test_every_property_has_a_description_and_no_outside_citation(schema: dict) -> None:
    models = {"(root)": schema, **schema["$defs"]}
    missing = [
        f"{name}.{key}"
        for name, node in models.items()
        for key, prop in node.get("properties", {}).items()
        if not prop.get("description")
    ]
    assert missing == []
    text = schema_text()
    for name in ("SPEC.md", "SCENARIOS.md", "ARCHITECTURE.md", "STYLE.md", "issue "):
        assert name not in text


def _variant(tmp_path: Path, params: dict, controller: str = "pid") -> Path:
    data = yaml.safe_load((ROOT / "scenarios" / "pid_step.yaml").read_text(encoding="utf-8"))
    data["controller"] = {"type": controller, "params": params}
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("controller", "params", "good"),
    [
        ("pid", {"kp": 100.0}, True),
        ("pid", {"kp": {"phi": 100.0}}, True),
        ("pid", {"kp": {"roll": 100.0}}, False),
        ("pid", {"kp": True}, False),
        ("pid", {"kq": 1.0}, False),
        ("smc", {"c": 20.0, "switching": "tanh"}, True),
        ("smc", {"c": 0.0}, False),
        ("btsmc", {"eta": {"phi": None}}, True),
        ("btsmc", {"eta": None}, False),
        ("btsmc", {"lambda": 3.0, "rbf_nodes": 7}, True),
        ("btsmc", {"yaw_convention": "degrees"}, False),
    ],
)
def test_controller_params_are_checked_per_type_as_the_loader_does(
    tmp_path: Path, schema: dict, controller: str, params: dict, good: bool
) -> None:
    path = _variant(tmp_path, params, controller)
    assert (check_file(path, schema) == []) is good
    try:
        load_scenario(path)
        loader_good = True
    except ScenarioError:
        loader_good = False
    assert loader_good is good


def test_cli_prints_the_schema_and_checks_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["schema"]) == 0
    assert capsys.readouterr().out == schema_text()
    out = tmp_path / "s.json"
    assert main(["schema", "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == schema_text()
    assert main(["schema", "--check", str(ROOT / "scenarios" / "pid_step.yaml")]) == 0
    assert "ok" in capsys.readouterr().out
    bad = _variant(tmp_path, {"kq": 1.0})
    assert main(["schema", "--check", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "controller.params" in err[0] and "kq" in err[0]


@pytest.mark.parametrize(
    ("name", "field", "message"),
    [
        ("unknown_reference_type.yaml", "references.phi.type", "'sin' is not one of: constant"),
        ("missing_reference_type.yaml", "references.phi", "missing required key 'type'"),
        ("unknown_nested_key.yaml", "references.phi.strat", "'strat' was unexpected"),
        ("bool_for_number.yaml", "references.phi.value", "True is not of type 'number'"),
        ("number_for_disturbance.yaml", "disturbances.0", "must be a mapping with a `type`"),
        ("unknown_controller_param.yaml", "controller.params.kq", "'kq' was unexpected"),
    ],
)
def test_check_names_the_field_inside_the_branch_its_type_picks(
    schema: dict, name: str, field: str, message: str
) -> None:
    (line,) = check_file(BAD / name, schema)
    assert f": {field}: " in line and message in line
