"""The MCAP log with the real Foxglove SDK writer and the real mcap readers.

Runs are short (0.2 to 1 s of simulated time) on real MuJoCo; the logs are read back with the
mcap library's indexed reader, its ROS 1 decoder (mcap-ros1-support) and protobuf.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from mcap_ros1.decoder import DecoderFactory

from btsmc import CHANNELS
from btsmc.logread import read_log, run_prefixes
from btsmc.recorders.mcap import SCENE_PERIOD_S, SCENE_RATE_HZ, McapLog, git_commit, partial_path
from btsmc.recorders.memory import MemoryRecorder
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import SINE_BTSMC, btsmc_scenario, topic_counts, write_scenario

EVERY_STEP = "log: {rate: null, compression: none}\n"
"""every control step, uncompressed: the log's every sample against the run's"""


@pytest.fixture(scope="module")
def btsmc_run(tmp_path_factory: pytest.TempPathFactory):
    """A 0.2 s BTSMC run on MuJoCo (2000 samples), logged at every control step without
    compression (`log: {rate: null, compression: none}`), with a memory copy beside it."""
    tmp = tmp_path_factory.mktemp("btsmc_log")
    path = btsmc_scenario(tmp)
    path.write_text(path.read_text() + EVERY_STEP)
    scenario = load_scenario(path)
    memory = MemoryRecorder()
    result = simulate(scenario, log=tmp / "logs", recorders=[memory])
    return scenario, result, memory, Path(result.log)


def test_counts_per_topic_match_the_steps(btsmc_run) -> None:
    scenario, result, _, path = btsmc_run
    assert result.status == "ok" and result.steps == 2000
    assert path.name.startswith("log-btsmc_btsmc_mujoco_") and path.suffix == ".mcap"
    assert not partial_path(path).exists()
    counts = topic_counts(path)
    n = result.steps  # one logged sample per control step, control step = physics step here
    for topic in ("/quad/tracking", "/quad/diagnostics"):
        assert counts[topic] == n
    every_3d = math.ceil(round(1 / (SCENE_RATE_HZ * scenario.timestep_s), 9))
    assert every_3d == 167
    assert counts["/tf"] == counts["/quad/body"] == math.ceil(n / every_3d) == 12
    assert counts["/quad/scene"] == 1  # once a second of simulated time, from t = 0
    assert set(counts) == {
        "/tf",
        "/quad/scene",
        "/quad/body",
        "/quad/tracking",
        "/quad/diagnostics",
    }
    assert all(t == t.lower() and (t.startswith("/quad/") or t == "/tf") for t in counts)


@pytest.mark.parametrize("kind", ["lz4", "zstd"])
def test_log_compression_is_the_scenario_s_and_reads_back_the_same(
    tmp_path: Path, btsmc_run, kind: str
) -> None:
    """`log.compression` compresses every chunk and changes nothing a reader sees."""
    _, plain_result, _, plain_path = btsmc_run
    text = SINE_BTSMC.format(name="log-btsmc", duration=0.2)
    text += f"log: {{rate: null, compression: {kind}}}\n"
    path = tmp_path / "compressed.yaml"
    path.write_text(text)
    result = simulate(load_scenario(path), log=tmp_path / "logs")
    with open(result.log, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.chunk_indexes and all(ci.compression == kind for ci in summary.chunk_indexes)
    assert Path(result.log).stat().st_size < 0.9 * plain_path.stat().st_size
    plain, packed = read_log(plain_path), read_log(Path(result.log))
    assert np.array_equal(plain.data.x, packed.data.x)
    assert np.array_equal(plain.data.diagnostics, packed.data.diagnostics)
    assert result.metrics == plain_result.metrics


def test_the_default_log_keeps_1_khz_in_zstd_chunks_and_the_metrics_of_every_step(
    tmp_path: Path, btsmc_run
) -> None:
    """Without a `log:` block a 1e-4 s run logs one control step in 10 (1 kHz) in zstd chunks;
    its metrics are still those of every control step, the every-step log's exactly."""
    _, every_result, _, every_path = btsmc_run
    path = tmp_path / "default.yaml"
    path.write_text(SINE_BTSMC.format(name="log-btsmc", duration=0.2))
    scenario = load_scenario(path)
    assert scenario.log_substeps == 10 and scenario.log_compression == "zstd"
    result = simulate(scenario, log=tmp_path / "logs")
    assert result.steps == 2000 and result.metrics == every_result.metrics
    counts = topic_counts(result.log)
    assert counts["/quad/tracking"] == counts["/quad/diagnostics"] == 200
    with open(result.log, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.chunk_indexes and all(ci.compression == "zstd" for ci in summary.chunk_indexes)
    assert Path(result.log).stat().st_size < 0.1 * every_path.stat().st_size
    kept, every = read_log(Path(result.log)).data, read_log(every_path).data
    assert np.array_equal(kept.t, every.t[::10]) and np.array_equal(kept.x, every.x[::10])


def test_summary_index_and_metadata_present(btsmc_run) -> None:
    scenario, result, _, path = btsmc_run
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count == 2 * 2000 + 2 * 12 + 1
        assert len(summary.chunk_indexes) >= 1
        assert all(ci.compression == "" for ci in summary.chunk_indexes)  # log.compression: none
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    run = meta["btsmc.run"]
    assert run["scenario_text"] == scenario.text
    assert json.loads(run["controller_params"]) == json.loads(
        # the parameters as flown: the tuning resolved for the actuation
        json.dumps(
            scenario.controller_params.for_actuation(scenario.actuation).resolved(), default=str
        )
    )
    assert json.loads(run["vehicle"])["mass_kg"] == pytest.approx(1.4)
    assert run["seed"] == "0" and run["plant"] == "mujoco" and run["controller"] == "btsmc"
    assert run["btsmc_version"] and run["mujoco_version"].count(".") >= 1
    assert run["python_version"] == ".".join(map(str, sys.version_info[:3]))
    assert run["git_commit"] == git_commit()
    assert run["wall_clock_start"].endswith("+00:00")
    assert "phi.surface" in json.loads(run["diagnostic_names"])
    done = meta["btsmc.summary"]
    assert done["status"] == "ok" and done["exit_code"] == "0" and done["steps"] == "2000"
    assert json.loads(done["metrics"]) == json.loads(json.dumps(result.metrics))


def test_stamps_are_simulation_time_and_values_round_trip(btsmc_run) -> None:
    """log time = publish time = header stamp = round(t * 1e9); float64 values are exact."""
    _, _, memory, path = btsmc_run
    decoder = DecoderFactory()
    seen = 0
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=["/quad/tracking"]):
            assert message.log_time == message.publish_time
            msg = decoder.decoder_for(channel.message_encoding, schema)(message.data)
            stamp = msg.header.stamp.secs * 10**9 + msg.header.stamp.nsecs
            assert stamp == message.log_time == round(memory.t[seen] * 1e9)
            assert msg.phi.state == memory.x[seen, 0] and msg.z.reference == memory.ref[seen, 3]
            assert msg.psi.error == memory.x[seen, 2] - memory.ref[seen, 2]
            seen += 1
    assert seen == memory.n
    back = read_log(path).data
    for name in ("t", "x", "ref", "x_rate", "ref_rate", "u_cmd", "u_real", "omega", "diagnostics"):
        assert np.array_equal(getattr(back, name), getattr(memory, name)), name
    assert np.array_equal(back.saturated, memory.saturated)
    assert np.array_equal(back.disturbance, memory.disturbance)
    assert back.disturbance[-1, 0] == pytest.approx(0.1055) and back.disturbance[0, 0] == 0.0


def _protobuf_class(schema):  # type: ignore[no-untyped-def]
    files = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
    pool = descriptor_pool.DescriptorPool()
    for fd in files.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))


def test_tf_and_scene_are_foxglove_messages_at_most_60_hz(btsmc_run) -> None:
    _, _, memory, path = btsmc_run
    times, frames = [], set()
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, _, message in reader.iter_messages(topics=["/tf"]):
            assert schema.name == "foxglove.FrameTransforms" and schema.encoding == "protobuf"
            tf = _protobuf_class(schema).FromString(message.data)
            stamp = tf.transforms[0].timestamp
            assert stamp.seconds * 10**9 + stamp.nanos == message.log_time
            frames |= {(t.parent_frame_id, t.child_frame_id) for t in tf.transforms}
            base = tf.transforms[0]
            i = int(np.searchsorted(np.rint(memory.t * 1e9), message.log_time))
            q = base.rotation
            assert (q.x, q.y, q.z, q.w) == tuple(memory.quat_xyzw[i])  # x, y, z, w order
            times.append(message.log_time)
        scenes = [
            _protobuf_class(s).FromString(m.data)
            for s, _, m in reader.iter_messages(topics=["/quad/scene"])
        ]
    assert min(np.diff(times)) >= 1e9 / SCENE_RATE_HZ
    assert ("world", "base_link") in frames and ("world", "reference") in frames
    assert {("base_link", f"rotor{i}") for i in range(1, 5)} <= frames
    ids = {e.id for e in scenes[0].entities}
    assert ids == {"vehicle", "reference", "rotor1", "rotor2", "rotor3", "rotor4"}
    vehicle = next(e for e in scenes[0].entities if e.id == "vehicle")
    assert vehicle.frame_id == "base_link" and vehicle.frame_locked and len(vehicle.cubes) == 3
    ghost = next(e for e in scenes[0].entities if e.id == "reference")
    assert all(c.color.a < 0.5 for c in ghost.cubes)


def test_json_schema_channels_carry_a_title(btsmc_run) -> None:
    with open(btsmc_run[3], "rb") as f:
        summary = make_reader(f).get_summary()
    for schema in summary.schemas.values():
        assert schema.name
        if schema.encoding == "jsonschema":
            assert json.loads(schema.data)["title"]


def test_log_rate_lowers_the_numeric_rate(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, name="rate", duration=3.0, timestep=0.001)
    path.write_text(path.read_text() + "log:\n  rate: 100\n")
    result = simulate(load_scenario(path), log=tmp_path / "logs")
    counts = topic_counts(Path(result.log))
    assert counts["/quad/tracking"] == 300  # 3000 steps / 10
    assert counts["/tf"] == counts["/quad/body"] == 150  # every 2nd sample: 50 Hz <= 60 Hz
    assert counts["/quad/scene"] == 3 == math.ceil(3.0 / SCENE_PERIOD_S)
    run = read_log(result.log)
    assert run.info.sample_period_s == pytest.approx(0.01)
    assert np.allclose(np.diff(run.data.t), 0.01)


def test_names_never_collide_and_no_log_writes_nothing(tmp_path: Path) -> None:
    scenario = load_scenario(write_scenario(tmp_path, name="twice", duration=0.05))
    logs = tmp_path / "logs"
    first = simulate(scenario, log=logs)
    second = simulate(scenario, log=logs)
    assert first.log != second.log and Path(first.log).is_file() and Path(second.log).is_file()
    quiet = tmp_path / "quiet"
    assert simulate(scenario).log is None
    assert not quiet.exists()


def test_two_runs_in_one_file_under_prefixes(tmp_path: Path) -> None:
    scenario = load_scenario(write_scenario(tmp_path, name="pair", duration=0.1))
    with McapLog(tmp_path / "pair.mcap") as log:
        simulate(scenario, recorders=[log.recorder("/mujoco")])
        simulate(scenario.with_overrides(plant="analytic"), recorders=[log.recorder("/analytic")])
    assert run_prefixes(log.path) == ["/mujoco", "/analytic"]
    counts = topic_counts(log.path)
    assert counts["/mujoco/quad/tracking"] == counts["/analytic/quad/tracking"] == 100
    analytic = read_log(log.path, "/analytic")
    assert analytic.info.plant == "analytic" and analytic.data.n == 100
    assert "/mujoco/quad/tracking" not in analytic.counts
    with open(log.path, "rb") as f:
        schema, _, message = next(make_reader(f).iter_messages(topics=["/analytic/tf"]))
    children = {
        t.child_frame_id for t in _protobuf_class(schema).FromString(message.data).transforms
    }
    assert "analytic/base_link" in children


def test_a_failed_run_still_closes_its_log(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, name="diverge", duration=2.0, timestep=0.01, plant="analytic",
                          actuation="ideal")  # fmt: skip
    path.write_text(
        path.read_text().replace(
            "  type: pid\n", "  type: pid\n  params: {kp: 100000, kd: 100000}\n"
        )
        # the flight envelope off: this run is about the numeric health check behind it
        + "limits: {tilt_deg: null, attitude_error: null, z_error: null, speed: null, rate: null}\n"
    )
    result = simulate(load_scenario(path), log=tmp_path / "logs")
    assert result.status == "failed" and result.exit_code == 3
    run = read_log(result.log)
    assert run.summary["status"] == "failed" and run.summary["exit_code"] == "3"
    assert run.data.n == result.steps == 2


def test_every_channel_named_in_the_docs_is_a_channel_name() -> None:
    """The tracking message holds the four channels, in CHANNELS order, under their names."""
    from btsmc.recorders.mcap import TRACKING

    assert [g for g, _ in TRACKING.groups][:4] == list(CHANNELS)
    assert TRACKING.field_paths[:3] == ("phi.reference", "phi.reference_rate", "phi.state")
