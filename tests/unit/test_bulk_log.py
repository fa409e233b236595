"""The compiled engine's bulk log encoder (btsmc/single/encode.py, btsmc/single/bulk.py): its
wire layout against `struct`'s, the test that chooses it per run, and the Sample path it leaves
to a run with another recorder (the log still the loop's, message by message). The log of a
run on the bulk path against the loop's is tests/unit/test_compiled_engine.py's
`test_the_log_holds_the_loops_messages`."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from btsmc.recorders.base import RunInfo, RunSummary
from btsmc.recorders.mcap import McapRecorder
from btsmc.recorders.mcap.topics import TRACKING, diagnostics_message
from btsmc.recorders.memory import MemoryRecorder
from btsmc.simulation import simulate
from btsmc.single.bulk import WireEncoder, bulk_feed
from btsmc.single.encode import TRACKING_VALUES
from btsmc.sweep import scenario_with
from tests.unit.test_batch import BASE, DISTURBANCES
from tests.unit.test_compiled_engine import _messages


def _values(n: int, width: int, flag: int | None, seed: int) -> np.ndarray:
    """Random float64 values with the awkward ones in (NaN, +-inf, -0.0, subnormal), and a
    bool column (1.0 / 0.0) at `flag`."""
    rng = np.random.default_rng(seed)
    values = rng.normal(size=(n, width)) * 10.0 ** rng.integers(-300, 300, size=(n, width))
    values[0, :4] = (math.nan, math.inf, -math.inf, -0.0)
    values[1, 0] = 5e-324
    if flag is not None:
        values[:, flag] = rng.integers(0, 2, size=n)
    return values


@pytest.mark.parametrize("which", ["tracking", "pid", "smc"])
def test_the_wire_encoder_gives_struct_s_bytes(which: str) -> None:
    n = 50
    if which == "tracking":
        message, flag = TRACKING, 40
    else:
        names = (
            ("phi.i", "theta.i", "psi.i", "z.i")
            if which == "pid"
            else ("a.s", "b", "a.t", "c.x", "b")
        )
        message, flag = diagnostics_message(which, names)[0], None
    width = len(message.field_paths)
    assert (width == TRACKING_VALUES) == (which == "tracking")
    values = _values(n, width, flag, seed=len(which))
    header = np.zeros((n, 4), dtype=np.uint32)
    header[:, 0] = np.arange(n) + 2**32 - 10  # seq up to uint32's last values
    header[:, 1] = np.arange(n) * 7
    header[:, 2] = 999_999_999 - np.arange(n)
    got = WireEncoder(message).encode(header, values)
    pack = message.packer().pack
    for i in range(n):
        fields = [bool(v) if j == flag else float(v) for j, v in enumerate(values[i])]
        assert got[i] == pack(*header[i].tolist(), *fields), f"message {i}"


def _info(**change: object) -> RunInfo:
    base = {
        "scenario": "bulk",
        "plant": "analytic",
        "actuation": "rotors",
        "controller": "pid",
        "seed": 0,
        "duration_s": 1.0,
        "timestep_s": 1e-3,
        "control_period_s": 1e-3,
        "sample_period_s": 1e-3,
        "n_samples": 1000,
        "diagnostic_names": ("phi.i", "theta.i", "psi.i", "z.i"),
    }
    return RunInfo(**{**base, **change})  # type: ignore[arg-type]


def test_the_bulk_path_is_chosen_per_run_by_one_test(tmp_path: Path) -> None:
    """Every recorder an McapRecorder that writes only tracking, diagnostics and the 3-D
    topics: the bulk path; sensors, wind, a position path or another recorder: the Sample
    path (None)."""
    refs, mx = np.zeros((4, 5)), np.zeros(13)

    def chosen(info: RunInfo, extra: tuple = ()) -> bool:
        rec = McapRecorder(tmp_path / f"{len(list(tmp_path.iterdir()))}.mcap")
        rec.start(info)
        try:
            return bulk_feed([rec, *extra], info, refs, mx, lambda row: None) is not None
        finally:
            rec.close(RunSummary("ok", 0, 0.0, {}))

    assert chosen(_info())
    assert bulk_feed([], _info(), refs, mx, lambda row: None) is None  # no recorder
    assert not chosen(_info(sensing=True))
    assert not chosen(_info(wind=True))
    assert not chosen(_info(position_path=((0.0, 0.0, 1.0),)))
    assert not chosen(_info(), (MemoryRecorder(),))


def test_a_run_with_another_recorder_keeps_the_sample_path_and_the_loop_s_log(
    tmp_path: Path,
) -> None:
    sc = scenario_with(
        BASE,
        {"duration": 0.3, "plant": "analytic", "actuation": "rotors", "disturbances": DISTURBANCES},
    )
    memories = (MemoryRecorder(), MemoryRecorder())
    loop = simulate(sc, engine="loop", log=tmp_path, recorders=[memories[0]])
    compiled = simulate(sc, engine="compiled", log=tmp_path, recorders=[memories[1]])
    assert compiled.extra["engine"] == "compiled"
    assert _messages(Path(compiled.log)) == _messages(Path(loop.log))  # type: ignore[arg-type]
    assert memories[0].n == memories[1].n == 300
    for name in ("t", "ref", "x", "u_real", "omega", "saturated", "diagnostics"):
        assert np.array_equal(getattr(memories[0], name), getattr(memories[1], name)), name


def test_sine_and_ramp_references_log_the_loop_s_bytes(tmp_path: Path) -> None:
    """The bulk path's references of t (sine, ramp: btsmc/signals.py's laws compiled) are the
    loop's floats: the two logs hold the same messages."""
    sine = BASE.with_name("paper_sine.yaml")
    sc = scenario_with(sine, {"duration": 0.3, "plant": "analytic", "actuation": "rotors"})
    loop = simulate(sc, engine="loop", log=tmp_path)
    compiled = simulate(sc, engine="compiled", log=tmp_path)
    assert compiled.extra["engine"] == "compiled"
    got, expected = _messages(Path(compiled.log)), _messages(Path(loop.log))  # type: ignore[arg-type]
    assert len(got) > 600 and got == expected
