"""The MCAP log: every run as one file that replays in Foxglove / Lichtblick with no set-up.

Topics of a run (with topic prefix ''):

    /tf                  foxglove.FrameTransforms  world->base_link, base_link->rotor1..4,
                         world->reference (the ghost pose)                        <= 60 Hz
    /quad/body           btsmc/Body     position, velocity [world, m, m/s], orientation
                         (x, y, z, w), body_rates (p, q, r) [rad/s]                <= 60 Hz
    /quad/scene          foxglove.SceneUpdate  the vehicle and its translucent ghost  every 1 s
    /quad/tracking       btsmc/Tracking the control loop at each logged step: per channel
                         (phi, theta, psi, z) reference, reference_rate, state, rate, error =
                         state - reference (Eq. 17), error_rate; u_cmd.u1..u4 (the
                         controller's), u_real.u1..u4 (what the rotors produce, Eq. 10),
                         rotor_speed.w1..w4 [rad/s], saturation.w1..w4 [rad^2/s^2 clamped
                         away], saturated (any rotor); disturbance.tau_x, tau_y, tau_z [N m,
                         body], force_z [N, world]. One message, not one per concern: each
                         SDK log call costs about 1.5 us, the budget is about 12 us a sample
                                                                            every logged step
    /quad/diagnostics    btsmc/<Ctrl>Diagnostics  the controller's diagnostics: a name
                         'phi.surface' becomes the field `phi.surface` (plot path
                         /quad/diagnostics.phi.surface); absent when the controller has none
                                                                            every logged step

The numeric topics are fixed-size ROS 1 messages (ros1.py says why and how); their Header stamp
equals the log time. Every time is simulation time in ns, round(t * 1e9), with log time =
publish time = the in-message stamp. Quaternions are x, y, z, w.

The modules, one job each:

    writer.py    McapLog (one file, one run or several) and McapRecorder (one run)
    topics.py    topic names, the ROS 1 schemas, the per-sample packing
    scene.py     /tf, /quad/body, /quad/scene (the 3-D view)
    metadata.py  the btsmc.run and btsmc.summary records
    ros1.py      fixed-size ROS 1 messages: definition text, struct layout, parsing it back
    reader.py    read_log: a run back as full numpy arrays (the inverse of the writer)
    stream.py    the same run in one pass, batch by batch, in bounded memory (btsmc report)
    recover.py   an indexed file rebuilt from a killed run's .mcap.partial

Several runs in one file (for `btsmc compare`): open one `McapLog` and take a recorder per run,
each with its own topic prefix; frames are prefixed too ('analytic/base_link'):

    with McapLog(Path("logs/compare.mcap")) as log:
        simulate(scenario_a, recorders=[log.recorder("/mujoco")])
        simulate(scenario_b, recorders=[log.recorder("/analytic")])
    # log.path is the finished file; btsmc.logread.read_log(path, prefix="/analytic") reads one

`McapRecorder(path)` alone is the one-run case: it opens its own `McapLog` and closes it.
The readers (reader.py, stream.py, recover.py) are imported from their modules, so writing a log
never loads the mcap reading library.
"""

from btsmc.recorders.mcap.metadata import RUN_METADATA, SUMMARY_METADATA, git_commit
from btsmc.recorders.mcap.scene import SCENE_PERIOD_S, SCENE_RATE_HZ
from btsmc.recorders.mcap.topics import BODY, TRACKING, diagnostics_message
from btsmc.recorders.mcap.writer import (
    CHUNK_SIZE,
    FLUSH_INTERVAL_S,
    LIVE_PORT,
    PARTIAL_SUFFIX,
    McapLog,
    McapRecorder,
    log_file_name,
    partial_path,
    reserve_path,
)

__all__ = [
    "BODY",
    "CHUNK_SIZE",
    "FLUSH_INTERVAL_S",
    "LIVE_PORT",
    "PARTIAL_SUFFIX",
    "RUN_METADATA",
    "SCENE_PERIOD_S",
    "SCENE_RATE_HZ",
    "SUMMARY_METADATA",
    "TRACKING",
    "McapLog",
    "McapRecorder",
    "diagnostics_message",
    "git_commit",
    "log_file_name",
    "partial_path",
    "reserve_path",
]
