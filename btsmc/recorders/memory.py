"""A recorder that keeps the run in preallocated numpy arrays, for figures and comparisons."""

from __future__ import annotations

import numpy as np

from btsmc.recorders.base import RunInfo, RunSummary, Sample


class MemoryRecorder:
    """Arrays of shape (n_samples, ...) filled as the run goes; trimmed to what was recorded.

    Attributes after close: t [s]; ref, ref_rate, x, x_rate (n, 4) in CHANNELS order;
    u_cmd, u_real (n, 4) as (u1..u4); omega (n, 4) [rad/s]; saturated (n,) bool;
    disturbance (n, 4) as (tau_x, tau_y, tau_z [N m], F_z [N]); position (n, 3) [m];
    quat_xyzw (n, 4); diagnostics (n, k) named by `diagnostic_names`.
    """

    def __init__(self) -> None:
        self.info: RunInfo | None = None
        self.summary: RunSummary | None = None
        self.n = 0

    def start(self, info: RunInfo) -> None:
        n = info.n_samples
        self.info = info
        self.diagnostic_names = info.diagnostic_names
        self.t = np.zeros(n)
        self.ref = np.zeros((n, 4))
        self.ref_rate = np.zeros((n, 4))
        self.x = np.zeros((n, 4))
        self.x_rate = np.zeros((n, 4))
        self.u_cmd = np.zeros((n, 4))
        self.u_real = np.zeros((n, 4))
        self.omega = np.zeros((n, 4))
        self.saturated = np.zeros(n, dtype=bool)
        self.disturbance = np.zeros((n, 4))
        self.position = np.zeros((n, 3))
        self.quat_xyzw = np.zeros((n, 4))
        self.diagnostics = np.zeros((n, len(info.diagnostic_names)))
        self.n = 0

    def record(self, sample: Sample) -> None:
        i = self.n
        if i >= len(self.t):
            return
        s = sample.state
        self.t[i] = sample.t
        self.ref[i] = sample.ref.value
        self.ref_rate[i] = sample.ref.rate
        self.x[i] = (s.phi, s.theta, s.psi, s.z)
        self.x_rate[i] = (s.phi_rate, s.theta_rate, s.psi_rate, s.z_rate)
        self.u_cmd[i] = sample.u_cmd
        self.u_real[i] = sample.mix.realised_u
        self.omega[i] = sample.mix.rotor_speeds
        self.saturated[i] = sample.mix.any_saturated
        d = sample.disturbance
        self.disturbance[i] = (*d.torque_body, d.force_z)
        self.position[i] = s.position
        self.quat_xyzw[i] = s.quat_xyzw
        if len(sample.diagnostics):
            self.diagnostics[i] = sample.diagnostics
        self.n = i + 1

    def close(self, summary: RunSummary) -> None:
        self.summary = summary
        n = self.n
        for name in (
            "t",
            "ref",
            "ref_rate",
            "x",
            "x_rate",
            "u_cmd",
            "u_real",
            "omega",
            "saturated",
            "disturbance",
            "position",
            "quat_xyzw",
            "diagnostics",
        ):
            setattr(self, name, getattr(self, name)[:n])

    @property
    def error(self) -> np.ndarray:
        """e = x - x_d (n, 4)."""
        return self.x - self.ref
