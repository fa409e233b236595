"""Property-based tests (hypothesis).

1. Random mutations of the bundled, valid scenario files (of their text, of their bytes, and of
   their parsed structure) never crash the loader: the file is either valid or refused with
   the one-line ScenarioError that names the file.
2. Random finite states and references within the scenarios' ranges never make a controller
   (with the parameters of each bundled scenario) produce a non-finite command or diagnostic,
   over a sequence of calls (the adaptive states evolve).
3. The barrier gain (Eq. 25 with the discrete-time guard) is finite for every finite s.
"""

from __future__ import annotations

import atexit
import math
import shutil
import tempfile
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from btsmc.controllers import make_controller
from btsmc.controllers.btsmc_law import barrier_gain
from btsmc.scenario import Scenario, ScenarioError, load_scenario
from btsmc.state import Reference, State
from btsmc.vehicle import load_vehicle
from tests.helpers import ROOT

VALID = sorted((ROOT / "scenarios").glob("*.yaml"))
TEXTS = [p.read_text(encoding="utf-8") for p in VALID]
SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
WORK = Path(tempfile.mkdtemp(prefix="btsmc-properties-"))
"""mutated files are written here (the loader reads files); removed when the tests end"""
atexit.register(shutil.rmtree, WORK, True)


def load_or_one_line(path: Path) -> Scenario | None:
    """The contract: a Scenario, or a ScenarioError whose text is one line naming the file."""
    try:
        scenario = load_scenario(path)
    except ScenarioError as exc:
        text = str(exc)
        assert len(text.splitlines()) == 1, text
        assert text.startswith(str(path)), text
        assert "Traceback" not in text
        return None
    # a valid file must give a runnable description of a run
    assert scenario.n_steps >= 1 and scenario.control_substeps >= 1
    assert math.isfinite(scenario.duration_s) and scenario.duration_s > 0
    scenario.references()(0.0)
    scenario.disturbances()(0.0)
    return scenario


def write(data: bytes) -> Path:
    path = WORK / "mutated.yaml"
    path.write_bytes(data)
    return path


def test_the_bundled_scenarios_are_valid() -> None:
    assert len(VALID) >= 4
    for path in VALID:
        assert load_or_one_line(path) is not None, path


# --- 1. mutations of valid files -----------------------------------------------------------

YAML_PIECES = [
    "-", ":", ": ", " ", "  ", "\n", "\t", "[", "]", "{", "}", ",", "'", '"', "#", "|", ">",
    "&a ", "*a", "<<: ", "? ", "!!python/object/apply:os.system ['true']", "!tag ", "!!str ",
    "!!binary ", "---\n", "...\n", "%YAML 1.2\n", "~", "null", "true", "no", ".nan", ".inf",
    "-.inf", "-1", "0", "1e999", "1e-3", "0x1F", "1_000", "99999999999999999999999", "é",
    "\u2028", "\x85", "\ufeff", "\x00", "\r", "type: sin", "channel: roll", "duration",
    "references", "controller", "params", "disturbances", "end: 0.1", "start: 1e9",
]  # fmt: skip


@st.composite
def text_mutation(draw: st.DrawFn) -> str:
    """A bundled file with up to 6 edits: deletions, insertions of YAML pieces or of any
    text, duplicated, dropped or swapped lines."""
    text = draw(st.sampled_from(TEXTS))
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["delete", "insert", "text", "dup", "drop", "swap"]))
        lines = text.split("\n")
        if op == "delete" and text:
            i = draw(st.integers(0, len(text) - 1))
            text = text[:i] + text[i + draw(st.integers(1, 20)) :]
        elif op in ("insert", "text"):
            i = draw(st.integers(0, len(text)))
            piece = draw(st.sampled_from(YAML_PIECES) if op == "insert" else st.text(max_size=12))
            text = text[:i] + piece + text[i:]
        elif op == "dup":
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i])
            text = "\n".join(lines)
        elif op == "drop":
            del lines[draw(st.integers(0, len(lines) - 1))]
            text = "\n".join(lines)
        elif op == "swap" and len(lines) > 1:
            i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
    return text


@SETTINGS
@given(text_mutation())
def test_text_mutations_never_crash_the_loader(text: str) -> None:
    load_or_one_line(write(text.encode("utf-8", "surrogatepass")))


@SETTINGS
@given(
    st.sampled_from(TEXTS),
    st.lists(st.tuples(st.floats(0, 1), st.binary(min_size=1, max_size=4)), max_size=4),
)
def test_byte_mutations_never_crash_the_loader(text: str, edits: list) -> None:
    data = bytearray(text.encode("utf-8"))
    for where, junk in edits:
        i = int(where * len(data))
        data[i : i + len(junk)] = junk
    load_or_one_line(write(bytes(data)))


def _paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, (*prefix, i))
    return out


SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=20)
    | st.sampled_from(["step", "sine", "ramp", "constant", "pulse", "noise", "phi", "z", "pid"])
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)


@SETTINGS
@given(st.sampled_from(TEXTS), st.data())
def test_structure_mutations_never_crash_the_loader(text: str, data: st.DataObject) -> None:
    """Replace, delete or add a value anywhere in the parsed file, then write it back."""
    tree = yaml.safe_load(text)
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(_paths(tree)))
        op = data.draw(st.sampled_from(["replace", "delete", "add"]))
        if not path:
            if op == "replace":
                tree = data.draw(VALUES)
            continue
        parent = tree
        try:
            for part in path[:-1]:
                parent = parent[part]
            if op == "replace":
                parent[path[-1]] = data.draw(VALUES)
            elif op == "delete":
                del parent[path[-1]]
            elif isinstance(parent, dict):
                parent[data.draw(st.text(min_size=1, max_size=10))] = data.draw(VALUES)
            elif isinstance(parent, list):
                parent.append(data.draw(VALUES))
        except (KeyError, IndexError, TypeError):
            continue  # the path went away with an earlier edit
    load_or_one_line(write(yaml.safe_dump(tree, allow_unicode=True).encode("utf-8")))


# --- 2. controllers never produce a non-finite command -------------------------------------

CONTROLLER_CASES = []
for _path in VALID:
    _scenario = load_scenario(_path)
    CONTROLLER_CASES.append((_path.name, _scenario))
for _name in ("pid", "smc", "btsmc"):  # and every controller at its defaults
    CONTROLLER_CASES.append(
        (f"defaults-{_name}", load_scenario(VALID[0]).with_overrides(controller=_name))
    )
VEHICLE = load_vehicle()

# the scenarios' ranges: the paper's references reach 1 rad (sine) and 0.2 t m (ramp, 20 s)
ANGLE_RAD = 1.0
RATE_RAD_S = 20.0
Z_M = 5.0
Z_RATE_M_S = 10.0


def _finite(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def state_and_reference(draw: st.DrawFn, t: float) -> tuple[State, Reference]:
    angles = [draw(_finite(-ANGLE_RAD, ANGLE_RAD)) for _ in range(2)]
    psi = draw(_finite(-2 * math.pi, 2 * math.pi))
    rates = [draw(_finite(-RATE_RAD_S, RATE_RAD_S)) for _ in range(3)]
    z, z_rate = draw(_finite(-Z_M, Z_M)), draw(_finite(-Z_RATE_M_S, Z_RATE_M_S))
    state = State(
        t, angles[0], angles[1], psi, rates[0], rates[1], rates[2], z, z_rate,
        (0.0, 0.0, z), (0.0, 0.0, z_rate), (0.0, 0.0, 0.0, 1.0), tuple(rates),  # type: ignore[arg-type]
        (400.0, 400.0, 400.0, 400.0),
    )  # fmt: skip
    value = tuple(draw(_finite(-b, b)) for b in (ANGLE_RAD, ANGLE_RAD, ANGLE_RAD, Z_M))
    rate = tuple(draw(_finite(-2.0, 2.0)) for _ in range(4))
    accel = tuple(draw(_finite(-2.0, 2.0)) for _ in range(4))
    return state, Reference(value, rate, accel)  # type: ignore[arg-type]


@SETTINGS
@given(
    case=st.sampled_from(CONTROLLER_CASES),
    t0=_finite(0.0, 20.0),
    n=st.integers(1, 25),
    data=st.data(),
)
def test_controllers_never_command_non_finite(case: tuple, t0: float, n: int, data) -> None:  # type: ignore[no-untyped-def]
    name, scenario = case
    dt = scenario.control_period_s
    controller = make_controller(scenario.controller, scenario.controller_params, VEHICLE, dt)
    controller.reset()
    for k in range(n):
        t = t0 + k * dt
        state, ref = data.draw(state_and_reference(t))
        u = controller(t, state, ref)
        assert len(u) == 4 and all(math.isfinite(x) for x in u), (name, t, state, ref, u)
        diag = dict(zip(controller.diagnostic_names, controller.diagnostics, strict=True))
        assert all(math.isfinite(v) for v in diag.values()), (name, diag)
        for key, gain in diag.items():
            if key.endswith("switching_gain"):
                assert gain > 0.0, (name, key, gain)


# --- 3. the barrier gain ------------------------------------------------------------------


@SETTINGS
@given(
    s=st.floats(allow_nan=False, allow_infinity=False),
    mu=_finite(1e-6, 1e6),
    eta=_finite(1e-6, 1e6),
    guard=_finite(1e-9, 0.999),
)
def test_the_barrier_gain_is_finite_for_every_finite_surface(
    s: float, mu: float, eta: float, guard: float
) -> None:
    gain = barrier_gain(s, mu, eta, guard)
    assert math.isfinite(gain)
    low, high = eta * math.sqrt(mu), mu * eta / math.sqrt(guard * mu)
    assert low * (1 - 1e-9) <= gain <= high * (1 + 1e-6)  # 1e-6: mu - (1 - guard) mu rounds
