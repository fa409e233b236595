"""A fuzz of the bundled scenarios through the CLI: `validate`, then a shortened `run`.

Each example takes one of scenarios/*.yaml and mutates it (one to three steps, each a number
scaled, a leaf changed to another type, a key dropped, or an unknown key added), sets the duration to
a few control steps so that every run is short, writes it, and calls the CLI's `main` in this
process. Whatever the file holds, the exit is 0 (ok), 2 (bad input) or 3 (the run failed or
was lost), never 1 (a bug in btsmc), stderr holds no traceback, and `--json` lines parse.
The time step and the duration are left alone by the mutations (a 1 ns step would make a
valid but hour-long run), as are the integers' sizes (a million RBF nodes is valid too).
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import tempfile
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from btsmc.cli.main import main
from tests.helpers import ROOT

BUNDLED = sorted((ROOT / "scenarios").glob("*.yaml"))
DOCS = {p.name: yaml.safe_load(p.read_text(encoding="utf-8")) for p in BUNDLED}
FIXED = {("duration",), ("timestep",), ("version",)}
"""left alone: the run's length (below) and the format version (any change is bad input, so
changing it would only waste examples)"""
SHORT_S = 0.02
"""the duration every mutated scenario is given [s]"""

Path_ = tuple[Any, ...]


def _nodes(doc: Any, path: Path_ = ()) -> list[tuple[Path_, Any]]:
    """Every (path, value) under `doc`, mappings and lists walked, `doc` itself first."""
    out = [(path, doc)]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _nodes(v, (*path, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _nodes(v, (*path, i))
    return out


def _parent(doc: Any, path: Path_) -> Any:
    for key in path[:-1]:
        doc = doc[key]
    return doc


def _scaled(draw: st.DrawFn, old: int | float) -> int | float:
    """`old` times a factor, of the same type (an integer stays one)."""
    factor = draw(st.sampled_from([1.5, 0.5, 10.0, 100.0, 1e200, -1.0, 0.0, 1e-9]))
    value = old * factor
    return int(value) if isinstance(old, int) and not isinstance(old, bool) else value


def _new_value(draw: st.DrawFn, old: Any) -> Any:
    """Another value for `old`, most often of another type."""
    other = st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-5, 64),
        st.text(max_size=6),
        st.booleans(),
        st.none(),
        st.lists(st.floats(-10.0, 10.0), max_size=3),
        st.dictionaries(st.sampled_from(["phi", "z", "type", "value", "x"]), st.integers(0, 3)),
    )
    return draw(other)


@st.composite
def mutated(draw: st.DrawFn) -> tuple[str, Any]:
    name = draw(st.sampled_from(sorted(DOCS)))
    doc = copy.deepcopy(DOCS[name])
    for _ in range(draw(st.integers(1, 3))):
        nodes = [(p, v) for p, v in _nodes(doc) if p and p not in FIXED]
        leaves = [(p, v) for p, v in nodes if not isinstance(v, dict | list)]
        numbers = [(p, v) for p, v in leaves if isinstance(v, int | float)]
        op = draw(st.sampled_from(["scale", "scale", "scale", "scale", "retype", "drop", "add"]))
        if op == "add":
            maps = [p for p, v in _nodes(doc) if isinstance(v, dict)]
            where = draw(st.sampled_from(maps))
            key = draw(st.sampled_from(["extra", "gain", "phi", "type", "rate"]))
            target = doc
            for k in where:
                target = target[k]
            target[f"unknown_{key}"] = _new_value(draw, 1.0)
            continue
        pool = {"scale": numbers, "retype": leaves}.get(op, nodes)
        if not pool:
            continue
        path, old = draw(st.sampled_from(pool))
        parent = _parent(doc, path)
        if op == "drop":
            del parent[path[-1]]
        elif op == "scale":
            parent[path[-1]] = _scaled(draw, old)
        else:
            parent[path[-1]] = _new_value(draw, old)
    if isinstance(doc, dict):
        doc["duration"] = SHORT_S
    return name, doc


def _cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def _check(code: int, out: str, err: str, allowed: set[int]) -> None:
    assert code in allowed, (code, err)
    assert "Traceback" not in err and "internal error" not in err, err
    for line in out.splitlines():
        json.loads(line)  # every --json line parses (no NaN, no Infinity)


@settings(
    max_examples=80,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)
@given(mutated())
def test_a_mutated_bundled_scenario_is_never_a_bug(case: tuple[str, Any]) -> None:
    name, doc = case
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / name
        path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
        code, out, err = _cli("validate", str(path), "--json")
        _check(code, out, err, {0, 2})
        if code != 0:
            return
        code, out, err = _cli("run", str(path), "--json", "--no-log")
        _check(code, out, err, {0, 2, 3})
        assert len(out.splitlines()) == (0 if code == 2 else 1)


def test_the_fuzz_can_fail() -> None:
    """The check is not vacuous: a file that is bad input is exit 2 with one line, not 0."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bad.yaml"
        doc = copy.deepcopy(DOCS["pid_step.yaml"])
        doc["duration"] = "soon"
        path.write_text(yaml.safe_dump(doc), encoding="utf-8")
        code, out, err = _cli("run", str(path), "--json", "--no-log")
    assert code == 2 and out == "" and len(err.splitlines()) == 1
