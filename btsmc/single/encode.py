"""The values of the compiled engine's /quad/tracking messages, a chunk of kernel rows
(btsmc/batch/single.py SAMPLE_*) at once, in compiled code (docs/engines.md, "How it works").

The reference of t is btsmc/batch/laws.py's `reference` (the signal laws of btsmc/signals.py)
and the mixer's output of u is btsmc/mixer.py's `mixer_outputs` (Eq. 11, then Eq. 10): the very
functions the per-case loop's `ReferenceSet` and `Mixer` call, so the floats are the loop's.
btsmc/single/bulk.py lays them out as the messages' bytes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from btsmc.batch.laws import reference
from btsmc.batch.single import SAMPLE_DIST, SAMPLE_STATE, SAMPLE_T, SAMPLE_U
from btsmc.mixer import mixer_outputs

TRACKING_VALUES = 45
"""the fields of btsmc/Tracking after its Header (btsmc/recorders/mcap/topics.py TRACKING), in
wire order: `tracking_values`' columns (btsmc/single/bulk.py checks the layout)"""
TRACKING_LAYOUT = {0: "phi.reference", 23: "z.error_rate", 24: "u_cmd.u1", 28: "u_real.u1",
                   32: "rotor_speed.w1", 36: "saturation.w1", 40: "saturated",
                   41: "disturbance.tau_x", 44: "disturbance.force_z"}  # fmt: skip
"""the columns `tracking_values` writes, by the tracking message's field paths"""


@njit(cache=True, nogil=True)
def tracking_values(rows: np.ndarray, refs: np.ndarray, mx: np.ndarray, out: np.ndarray) -> None:
    """The values of each row's /quad/tracking message after its Header, in wire order, into
    out (rows, TRACKING_VALUES): per channel (phi, theta, psi, z) the reference of t and its
    rate, the state and its rate, their errors (state - reference, Eq. 17); u_cmd; the
    mixer's u_real (Eq. 10), rotor speeds [rad/s] and saturation [rad^2/s^2]; saturated (1.0
    or 0.0); the disturbance (tau_x, tau_y, tau_z [N m], f_z [N]).

    rows: (samples, cols) kernel rows (btsmc/batch/single.py SAMPLE_*); refs: (4, REF_COLS)
    the channels' reference rows; mx: (MIX_COLS,) the mixer's constants (the run's packed
    ControlLaw, btsmc/batch/control.py)."""
    for i in range(rows.shape[0]):
        row = rows[i]
        o = out[i]
        t = row[SAMPLE_T]
        for c in range(4):
            r = reference(refs[c], t)
            if c < 3:  # State's phi, theta, psi at 1..3, their rates at 4..6
                x, dx = row[SAMPLE_STATE + 1 + c], row[SAMPLE_STATE + 4 + c]
            else:  # z, z_rate at 7, 8
                x, dx = row[SAMPLE_STATE + 7], row[SAMPLE_STATE + 8]
            j = 6 * c
            o[j], o[j + 1], o[j + 2], o[j + 3] = r[0], r[1], x, dx
            o[j + 4], o[j + 5] = x - r[0], dx - r[1]
        u = (row[SAMPLE_U], row[SAMPLE_U + 1], row[SAMPLE_U + 2], row[SAMPLE_U + 3])
        _, speeds, realised, saturated, lost, _ = mixer_outputs(mx, u)
        for k in range(4):
            o[24 + k] = u[k]
            o[28 + k] = realised[k]
            o[32 + k] = speeds[k]
            o[36 + k] = lost[k]
            o[41 + k] = row[SAMPLE_DIST + k]
        o[40] = 1.0 if saturated[0] or saturated[1] or saturated[2] or saturated[3] else 0.0
