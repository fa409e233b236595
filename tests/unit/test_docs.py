"""The README and docs/ stay right: the README's size and links, the command table and the code
constants the docs quote, the examples' flags, and a docstring on every public name the API
reference documents (docs/reference/). The slow half, which builds the site and reruns the
quoted examples, is tests/integration/test_docs_site.py."""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import math
import re
import shlex
import sys
from pathlib import Path
from types import ModuleType

import pytest

from btsmc.cli.main import build_parser
from tests.helpers import ROOT

README = ROOT / "README.md"
DOCS = ROOT / "docs"
README_LIMIT_BYTES = 12 * 1024
"""the README introduces; the rest lives under docs/"""


def gen_docs() -> ModuleType:
    """scripts/gen_docs.py, the writer of the generated blocks, as a module (loaded once)."""
    if "gen_docs" in sys.modules:
        return sys.modules["gen_docs"]
    spec = importlib.util.spec_from_file_location("gen_docs", ROOT / "scripts" / "gen_docs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["gen_docs"] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def test_readme_is_an_introduction() -> None:
    size = len(README.read_bytes())
    assert size <= README_LIMIT_BYTES, (
        f"README.md is {size} bytes, the limit is {README_LIMIT_BYTES}"
    )


def test_readme_keeps_the_two_quick_start_commands() -> None:
    text = README.read_text(encoding="utf-8")
    run = "python3 -m venv .venv && .venv/bin/pip install -e . && .venv/bin/btsmc run scenarios/*.yaml"
    test = "python3 -m venv .venv && .venv/bin/pip install -q -e '.[test]' && .venv/bin/python -m pytest"
    assert run in text
    assert test in text
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert ci[-1] == test, ".ci/run must run exactly the README's test command"


def _links(text: str) -> list[str]:
    return re.findall(r"\]\(([^)\s]+)\)", text)


def test_readme_links_resolve() -> None:
    text = README.read_text(encoding="utf-8")
    missing = []
    for link in _links(text):
        if re.match(r"[a-z]+://", link):
            continue
        path, _, anchor = link.partition("#")
        target = (ROOT / path) if path else README
        broken_anchor = bool(anchor) and target.suffix == ".md" and anchor not in _anchors(target)
        if not target.exists() or broken_anchor:
            missing.append(link)
    assert not missing, f"README.md links to what does not exist: {missing}"


def _anchors(path: Path) -> set[str]:
    """The anchors Python-Markdown's toc gives the headings of `path`."""
    from markdown.extensions.toc import slugify

    out = set()
    for line in path.read_text(encoding="utf-8").splitlines():
        m = re.match(r"#{1,6} (.*)", line)
        if m:
            title = re.sub(r"[`*]", "", m.group(1))
            out.add(slugify(title, "-"))
    return out


def test_the_anchor_rule_matches_the_site() -> None:
    assert "btsmc-paper" in _anchors(DOCS / "commands.md")
    assert "editor-support-and-the-json-schema" in _anchors(DOCS / "scenarios.md")


def test_the_command_table_is_the_parsers() -> None:
    gen = gen_docs()
    stale = gen.stale({"commands"})
    assert not stale, f"run `python scripts/gen_docs.py --write`: stale {stale}"
    table = gen.command_table()
    for flag in (
        "--duration",
        "--timestep",
        "--no-log",
        "--dry-run",
        "--threshold",
        "--limit",
        "--cluster",
    ):
        assert flag in table


def test_every_generated_block_is_known() -> None:
    gen = gen_docs()
    found = {name for f in gen.FILES for name in gen.blocks_in((ROOT / f).read_text("utf-8"))}
    assert found <= set(gen.BLOCKS)
    assert {"commands", "json-example", "plugin-example", "quickstart-logs"} <= found


def test_the_staleness_check_sees_a_change() -> None:
    gen = gen_docs()
    text = "<!-- gen:commands -->\n| a stale table |\n<!-- /gen:commands -->\n"
    fresh = gen.regenerate(text, {"commands"}, {})
    assert "btsmc run" in fresh
    assert gen.normalized(fresh) != gen.normalized(text)
    # wall-clock times are the only part left out of the comparison
    assert gen.normalized('"wall_s":1.5,') == gen.normalized('"wall_s":21.25,')
    assert gen.normalized("wall=0.75 s") == gen.normalized("wall=1.11 s")
    assert gen.normalized('"rmse":0.0124') != gen.normalized('"rmse":0.0123')


def _readme_commands() -> list[str]:
    lines = []
    for block in re.findall(r"```(?:sh|console)\n(.*?)```", README.read_text("utf-8"), re.S):
        for line in block.splitlines():
            line = line.removeprefix("$ ")
            if line.startswith("btsmc "):
                lines.append(line.split("  #")[0].strip())
    return lines


def test_the_readme_examples_parse() -> None:
    """Every `btsmc ...` example in the README is accepted by the argument parser."""
    commands = _readme_commands()
    names = {shlex.split(c)[1] for c in commands}
    assert names >= {"run", "validate", "paper", "compare", "report", "recover", "sweep", "schema"}
    parser = build_parser()
    for command in commands:
        parser.parse_args(shlex.split(command)[1:])


def _sci(value: float) -> str:
    """1000.0 as the docs write it: 1e3."""
    mantissa, exponent = f"{value:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _constants() -> list[tuple[str, str]]:
    """(docs file, a phrase it must hold) for the code constants the docs quote."""
    from btsmc import health, loop, metrics
    from btsmc.compare import core

    return [
        ("docs/commands.md", f"every {loop.CHUNK_STEPS} steps"),
        ("docs/commands.md", f"|rate| ≥ {_sci(health.MAX_RATE_RAD_S)} rad/s"),
        ("docs/commands.md", f"|ψ| ≥ {_sci(health.MAX_YAW_RAD)} rad"),
        ("docs/commands.md", f"|z| ≥ {_sci(health.MAX_POSITION_M)} m"),
        ("docs/commands.md", f"|ż| ≥ {_sci(health.MAX_SPEED_M_S)} m/s"),
        ("docs/metrics.md", f"{metrics.SETTLING_BAND:g}\\,\\lvert x_f - x_0\\rvert"),
        ("docs/metrics.md", f"default {core.DEFAULT_THRESHOLD:g} rad or m"),
    ]


def _design_constants() -> list[tuple[str, str]]:
    """(docs file, phrase) for the vehicle's, the envelope's and PID's numbers in design.md."""
    from btsmc.controllers.pid import PIDParams
    from btsmc.envelope import LimitsSpec
    from btsmc.vehicle import load_vehicle

    v = load_vehicle()
    hover, top = v.hover_speed_rad_s, v.omega_max_rad_s
    thrust_to_weight = 4.0 * v.thrust_coeff * top**2 / (v.mass_kg * v.gravity_m_s2)
    limits, pid = LimitsSpec(), PIDParams()
    return [
        ("docs/design.md", f"ω_max = {top:g} rad/s"),
        ("docs/design.md", f"thrust-to-weight ratio of {thrust_to_weight:.1f}"),
        (
            "docs/design.md",
            f"hover is at {hover:.1f} rad/s, {100 * hover / top:.0f} % of the limit",
        ),
        ("docs/design.md", f"τ_m = {1e3 * v.motor_time_constant_s:g} ms"),
        (
            "docs/design.md",
            f"tilt {limits.tilt_deg:g}°, attitude error {limits.attitude_error:g} rad, height "
            f"error {limits.z_error:g} m, vertical speed {limits.speed:g} m/s, body rate "
            f"{limits.rate:g} rad/s",
        ),
        (
            "docs/design.md",
            f"K_d = {pid.kd.phi:g}, K_p = {pid.kp.phi:g}, K_i = {pid.ki.phi:g}",
        ),
    ]


@pytest.mark.parametrize(("path", "phrase"), _constants() + _design_constants())
def test_the_docs_quote_the_code_constants(path: str, phrase: str) -> None:
    text = " ".join((ROOT / path).read_text(encoding="utf-8").split())
    assert phrase in text


def test_the_metrics_glossary_defines_every_metric() -> None:
    from btsmc.metrics import METRIC_NAMES

    text = (DOCS / "metrics.md").read_text(encoding="utf-8")
    for name in METRIC_NAMES:
        assert f"| `{name}" in text, f"docs/metrics.md does not define {name}"


# --- the API reference: a docstring on every public name ---------------------------------------


def reference_names() -> list[str]:
    """The dotted names the API reference pages render (`::: NAME` lines)."""
    names = []
    for page in sorted((DOCS / "reference").glob("*.md")):
        names += re.findall(r"^::: ([\w.]+)$", page.read_text(encoding="utf-8"), re.M)
    return names


def _resolve(dotted: str) -> object:
    module_name, _, attr = dotted.rpartition(".")
    try:
        return importlib.import_module(dotted)
    except ModuleNotFoundError:
        return getattr(importlib.import_module(module_name), attr)


def _own_doc(obj: object) -> str:
    """`obj`'s own docstring: a class's, not one it inherits (Protocol has one of its own)."""
    doc = vars(obj).get("__doc__") if inspect.isclass(obj) else getattr(obj, "__doc__", None)
    return (doc or "").strip()


def _protocol_doc(attr: str) -> str:
    """The docstring of the Recorder protocol's method `attr`, which its implementations keep."""
    from btsmc.recorders.base import Recorder

    method = vars(Recorder).get(attr)
    return _own_doc(method) if method is not None else ""


def _undocumented(obj: object, name: str) -> list[str]:
    """`name` and its public members that have no docstring of their own."""
    out = [] if _own_doc(obj) else [name]
    if inspect.isclass(obj):
        for attr, value in vars(obj).items():
            if attr.startswith("_"):
                continue
            if isinstance(value, property):
                target = value.fget
            elif isinstance(value, (staticmethod, classmethod)):
                target = value.__func__
            elif inspect.isfunction(value):
                target = value
            else:
                continue
            if not (_own_doc(target) or _protocol_doc(attr)):
                out.append(f"{name}.{attr}")
    return out


def test_the_reference_has_names() -> None:
    names = reference_names()
    assert {
        "btsmc.simulation.load_scenario",
        "btsmc.simulation.simulate",
        "btsmc.many.simulate_many",
        "btsmc.batch.run_batch",
    } <= set(names)
    assert "btsmc.controllers.base.Controller" in names
    assert "btsmc.recorders.base.Recorder" in names


@pytest.mark.parametrize("name", reference_names())
def test_every_public_name_in_the_reference_has_a_docstring(name: str) -> None:
    missing = _undocumented(_resolve(name), name)
    assert not missing, f"no docstring: {missing}"


def test_the_docstring_check_sees_a_missing_one() -> None:
    class Bare:
        """documented"""

        def method(self) -> None:
            pass

        @property
        def value(self) -> int:
            return 1

        def record(self, sample: object) -> None:
            pass  # documented by the Recorder protocol

    class Undocumented(Bare):
        pass

    assert _undocumented(Bare, "Bare") == ["Bare.method", "Bare.value"]
    assert _undocumented(Undocumented, "Undocumented") == ["Undocumented"]


def test_the_log_defaults_are_the_formats() -> None:
    """docs/scenarios.md's `log` table gives the defaults the format has."""
    from btsmc.scenario.spec import LogSpec

    text = (DOCS / "scenarios.md").read_text(encoding="utf-8")
    section = text[text.index("## Log") : text.index("## Limits")]
    defaults = {
        m.group(1): m.group(2).strip()
        for m in re.finditer(r"^\| `(\w+)` \| [^|]+ \| ([^|]+) \|", section, re.M)
    }
    spec = LogSpec()
    assert defaults["rate"] == ("every control step" if spec.rate is None else f"{spec.rate:g}")
    assert defaults["compression"] == f"`{spec.compression}`"


def test_the_readme_scenario_loads(tmp_path: Path) -> None:
    """The README's scenario example is a valid scenario file."""
    from btsmc.scenario import load_scenario

    blocks = re.findall(r"```yaml\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks
    path = tmp_path / "readme.yaml"
    path.write_text(blocks[0], encoding="utf-8")
    scenario = load_scenario(path)
    assert scenario.name == "my-step"
    assert scenario.duration_s == 5.0


# --- docs/model.md: the vehicle's numbers, from the bundled MJCF -------------------------------


def _model_table(heading: str) -> dict[str, str]:
    """{first cell: value cell} of the table under `heading` in docs/model.md."""
    text = (DOCS / "model.md").read_text(encoding="utf-8")
    section = text[text.index(heading) :]
    section = section[: section.index("\n## ", 1)] if "\n## " in section[1:] else section
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and len(cells) >= 3 and not set(cells[0]) <= {"-"}:
            rows[cells[0]] = cells[1] if heading == "## Table 1 parameters" else cells[2]
    return rows


def _numbers(cell: str) -> list[float]:
    return [
        float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", cell.replace("−", "-"))
    ]


def _agrees(quoted: float, value: float) -> bool:
    """`quoted` is `value` to the digits it shows (a relative 1e-3 covers 4 and more)."""
    return math.isclose(quoted, value, rel_tol=1e-3, abs_tol=0.0)


def test_model_md_coefficients_are_the_bundled_vehicles() -> None:
    from btsmc.dynamics import ModelCoefficients, YawConvention
    from btsmc.vehicle import load_vehicle

    v = load_vehicle()
    torque = ModelCoefficients.from_vehicle(v)
    paper = ModelCoefficients.from_vehicle(v, YawConvention.PAPER)
    rows = _coefficient_rows()
    for i in range(1, 10):
        assert _agrees(_numbers(rows[f"$f_{i}$"])[0], getattr(torque, f"f{i}")), f"f{i}"
    assert _agrees(_numbers(rows["$b_1$"])[0], torque.b1)
    assert _agrees(_numbers(rows["$b_2$"])[0], torque.b2)
    b3_torque, b3_paper = _numbers(rows["$b_3$"])[:2]
    assert _agrees(b3_torque, torque.b3)
    assert _agrees(b3_paper, paper.b3)


def _coefficient_rows() -> dict[str, str]:
    text = (DOCS / "model.md").read_text(encoding="utf-8")
    start = text.index("| coefficient | definition | value | unit |")
    rows = {}
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rows[cells[0]] = cells[2]
    return rows


def test_model_md_table_1_is_the_bundled_vehicle() -> None:
    from btsmc.vehicle import load_vehicle

    v = load_vehicle()
    rows = _model_table("## Table 1 parameters")
    expected = {
        "$m$": [v.mass_kg],
        "$d$": [v.arm_length_m],
        "$J_x, J_y, J_z$": list(v.inertia_kgm2),
        "$K_P$": [v.thrust_coeff],
        "$C_d$": [v.yaw_drag_coeff],
        "$J_r$": [v.rotor_inertia_kgm2],
        "$K_{fax} = K_{fay}$, $K_{faz}$": [v.rotational_drag[0], v.rotational_drag[2]],
        "$K_{fdx} = K_{fdy}$, $K_{fdz}$": [v.translational_drag[0], v.translational_drag[2]],
        "$g$": [v.gravity_m_s2],
        "$\\omega_{max}$": [v.omega_max_rad_s],
    }
    for name, values in expected.items():
        quoted = _numbers(rows[name])[: len(values)]
        assert len(quoted) == len(values), name
        assert all(_agrees(q, x) for q, x in zip(quoted, values, strict=True)), (
            name,
            quoted,
            values,
        )
    hover, top = v.hover_speed_rad_s, v.omega_max_rad_s
    full = 4.0 * v.thrust_coeff * top**2
    text = " ".join((DOCS / "model.md").read_text(encoding="utf-8").split())
    assert f"= {hover:.1f} rad/s, {100 * hover / top:.0f} % of" in text
    assert (
        f"give {full:.1f} N, a thrust-to-weight ratio of {full / (v.mass_kg * v.gravity_m_s2):.1f}"
        in text
    )


def test_every_name_btsmc_exports_is_in_the_reference() -> None:
    """What `from btsmc import ...` offers (its classes and functions) has a reference entry."""
    import btsmc

    rendered = [_resolve(name) for name in reference_names()]
    exported = [getattr(btsmc, name) for name in btsmc.__all__]
    missing = [
        name
        for name, obj in zip(btsmc.__all__, exported, strict=True)
        if (inspect.isclass(obj) or inspect.isfunction(obj)) and not any(obj is r for r in rendered)
    ]
    assert not missing, f"add to docs/reference/: {missing}"


@pytest.mark.parametrize(
    ("path", "heading", "column"),
    [
        ("docs/allocation.md", "## The flight envelope", 1),
        ("docs/scenarios.md", "## Limits", 2),
    ],
)
def test_the_envelope_defaults_are_the_formats(path: str, heading: str, column: int) -> None:
    """The `limits:` tables give the defaults LimitsSpec has."""
    from btsmc.envelope import LimitsSpec

    text = (ROOT / path).read_text(encoding="utf-8")
    text = text[text.index(heading) :]
    quoted = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > column and re.fullmatch(r"`\w+`", cells[0]):
            quoted.setdefault(cells[0].strip("`"), cells[column])
    for key, value in LimitsSpec().model_dump().items():
        assert float(quoted[key]) == value, f"{path}: limits.{key}"


def test_no_escaped_pipe_inside_code_in_the_docs() -> None:
    """`a\\|b` in a table cell shows its backslash on the site (Python-Markdown keeps it)."""
    found = [
        f"{page.name}: {m.group(0)}"
        for page in sorted(DOCS.rglob("*.md"))
        for m in re.finditer(r"`[^`\n]*\\\|[^`\n]*`", page.read_text(encoding="utf-8"))
    ]
    assert not found


def test_the_python_api_snippet_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    """docs/python-api.md's first example runs as written, from the repository's root."""
    text = (DOCS / "python-api.md").read_text(encoding="utf-8")
    snippet = re.findall(r"```python\n(.*?)```", text, re.S)[0]
    monkeypatch.chdir(ROOT)
    scope: dict[str, object] = {}
    exec(compile(snippet, "docs/python-api.md", "exec"), scope)
    result, memory = scope["result"], scope["memory"]
    assert result.status == "ok"  # type: ignore[attr-defined]
    assert result.metrics["rmse"]["phi"] > 0.0  # type: ignore[attr-defined]
    assert 0 < len(memory.t) <= result.steps  # type: ignore[attr-defined]
