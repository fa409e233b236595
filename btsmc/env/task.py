"""The dm_control `Task` of the environment: references, the mixer, rotor limits, the reward.

One agent step is one control period of the scenario. The agent's action is the paper's
(u1, u2, u3, u4) in SI units (thrust [N], differential forces u2, u3 [N], the yaw command u4 in
the scenario's yaw convention: [N m] under `torque`), or with `action="omega_sq"` the four rotor
speeds squared w_i^2 [rad^2/s^2]. Under `rotors` actuation the mixer (Eq. 11) clamps each w_i^2
to [0, w_max^2] as in `btsmc run`; under `ideal` it does not.

Observation (all float64, angles in rad, z in m, rates per second):

    time             ()   t [s]
    channels         (4,) phi, theta, psi, z
    channel_rates    (4,) their time derivatives
    reference        (4,) x_d of each channel at t
    reference_rate   (4,) x_d'
    reference_accel  (4,) x_d''
    error            (4,) e = x - x_d (Eq. 17)
    error_rate       (4,) e' = x' - x_d'
    body_rates       (3,) p, q, r [rad/s]
    quaternion       (4,) attitude body to world, x, y, z, w
    rotor_speeds     (4,) w_1..w_4 [rad/s]

With `sensors:` in the scenario (docs/sensing.md) every field above but the references is what
a controller would see: the estimator's output. `observe_truth=True` adds the true state as
`true_channels`, `true_channel_rates` and `true_error` (4,) each. The reward and the metrics are
always on the true state.

`normalized_actions=True` takes actions in [-1, 1]^4, mapped affinely onto the SI box of
`action_spec` (a = low + (x + 1)/2 (high - low)), so that agent libraries that expect a
symmetric unit box (Gymnasium through Shimmy) see one; it needs the rotor limits (`rotors`).

Reward after each step: -sum_c w_c e_c^2 over phi, theta, psi, z at the new time, weights w_c
(`reward_weights`, default 1 each: rad^2 on the angles, m^2 on z). It is the negative of the
squared tracking error whose mean over the episode is the run's RMSE squared. A state that is
no longer finite (the vehicle is lost) gets LOST_REWARD instead.

The episode ends at the scenario's duration (discount 1, a time limit) or when the vehicle is
lost (discount 0): btsmc's health check found a non-finite or runaway state.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any

import numpy as np
from dm_control.suite import base
from dm_env import specs

from btsmc.env.physics import QuadrotorPhysics
from btsmc.metrics import RunMetrics
from btsmc.mixer import Mixer
from btsmc.scenario import Scenario
from btsmc.signals import DisturbanceSet, ReferenceSet
from btsmc.state import Reference, State, Vec4

ACTIONS = ("u", "omega_sq")
"""what an action is: (u1..u4) in SI units, or w_i^2 [rad^2/s^2]"""

LOST_REWARD = -1.0e6
"""the reward of a step whose tracking error is not finite (a lost vehicle)"""

OBSERVATION_SHAPES: dict[str, tuple[int, ...]] = {
    "time": (),
    "channels": (4,),
    "channel_rates": (4,),
    "reference": (4,),
    "reference_rate": (4,),
    "reference_accel": (4,),
    "error": (4,),
    "error_rate": (4,),
    "body_rates": (3,),
    "quaternion": (4,),
    "rotor_speeds": (4,),
}
TRUTH_SHAPES: dict[str, tuple[int, ...]] = {
    "true_channels": (4,),
    "true_channel_rates": (4,),
    "true_error": (4,),
}
"""what `observe_truth` adds to the observation"""


class QuadrotorTask(base.Task):
    """Track the scenario's references with (u1..u4) or w_i^2, one control period per step.

    After `reset`, `state` and `reference` are btsmc's `State` and `Reference` of the current
    observation (what a built-in controller takes), `time` its t [s], and `metrics` the same
    accumulator `btsmc run` uses, fed once per step with the action taken.
    """

    def __init__(
        self,
        scenario: Scenario,
        mixer: Mixer,
        references: ReferenceSet,
        disturbances: DisturbanceSet,
        *,
        action: str = "u",
        reward_weights: Vec4 = (1.0, 1.0, 1.0, 1.0),
        position: Any = None,
        normalized_actions: bool = False,
        observe_truth: bool = False,
    ) -> None:
        if action not in ACTIONS:
            raise ValueError(f"action must be one of {ACTIONS}, not {action!r}")
        if normalized_actions and not mixer.limits:
            raise ValueError("normalized_actions needs rotor limits (actuation: rotors)")
        self.normalized_actions = normalized_actions
        self.observe_truth = observe_truth
        self.truth: State | None = None
        """the true state (what the reward and metrics use; `state` is what a controller sees)"""
        super().__init__(random=scenario.seed)
        self.scenario = scenario
        self.mixer = mixer
        self.references = references
        self.disturbances = disturbances
        self.action = action
        self.reward_weights = tuple(float(w) for w in reward_weights)
        self.position = position
        """the position loop (references.position: btsmc/position/outer.py), or None"""
        self.metrics = RunMetrics(scenario)
        self.state: State | None = None
        self.reference: Reference | None = None
        self.time = 0.0

    # --- episode -------------------------------------------------------------------------------

    def initialize_episode(self, physics: QuadrotorPhysics) -> None:
        hover = physics.plant.vehicle.hover_speed_rad_s
        self.truth = physics.start_episode(
            self.scenario.initial_state(), (hover, hover, hover, hover), self.disturbances
        )
        self.state = physics.sensed_state()
        self.metrics = RunMetrics(self.scenario)
        self.time = 0.0
        if self.position is not None:
            self.position.reset()
        self.reference = self._reference_at(0.0)
        super().initialize_episode(physics)

    def _reference_at(self, t: float) -> Reference:
        """The references at t, from the position loop when the scenario flies a path."""
        if self.position is None:
            return self.references(t)
        return self.position(t, self.state)

    def before_step(self, action: Any, physics: QuadrotorPhysics) -> None:
        """The action becomes the w_i^2 held over the control period; the metrics take it."""
        values = np.asarray(action, dtype=float).reshape(-1).tolist()
        if len(values) != 4:
            raise ValueError(f"an action has 4 values, not {len(values)}")
        if self.normalized_actions:
            values = self._si(physics, values)
        state, ref = self.truth, self.reference
        assert state is not None and ref is not None, "reset() first"
        if self.action == "u":
            mix = self.mixer(tuple(values))  # type: ignore[arg-type]
            omega_sq, u, sat = mix.omega_sq, tuple(values), mix.any_saturated
        else:
            omega_sq, sat = self._limit(values)
            u = self.mixer.to_u(omega_sq)
        self.metrics.add(self.time, (state.phi, state.theta, state.psi, state.z), ref.value, u, sat)
        physics.command = omega_sq

    def _si(self, physics: QuadrotorPhysics, values: list[float]) -> list[float]:
        """A normalised action in [-1, 1] as the SI action: low + (x + 1)/2 (high - low)."""
        low, high = self._box()
        return [
            lo + 0.5 * (x + 1.0) * (hi - lo) for x, lo, hi in zip(values, low, high, strict=True)
        ]

    def _box(self) -> tuple[np.ndarray, np.ndarray]:
        """The SI action's bounds under rotor limits (see `action_spec`)."""
        hi = self.mixer.omega_sq_max
        if self.action == "omega_sq":
            return np.zeros(4), np.full(4, hi)
        m = self.mixer.matrix * hi  # Eq. 10 at the corners of the box [0, w_max^2]^4
        return np.minimum(m, 0.0).sum(axis=1), np.maximum(m, 0.0).sum(axis=1)

    def _limit(self, omega_sq: list[float]) -> tuple[Vec4, bool]:
        """w_i^2 within [0, w_max^2] under rotor limits, and whether one was clamped."""
        if not self.mixer.limits:
            return tuple(omega_sq), False  # type: ignore[return-value]
        hi = self.mixer.omega_sq_max
        kept = tuple(min(max(w, 0.0), hi) for w in omega_sq)
        return kept, kept != tuple(omega_sq)  # type: ignore[return-value]

    def after_step(self, physics: QuadrotorPhysics) -> None:
        self.truth = physics.vehicle_state
        self.state = physics.sensed_state()
        self.time = physics.elapsed_s
        self.reference = self._reference_at(self.time)
        super().after_step(physics)

    # --- what the agent sees -------------------------------------------------------------------

    def action_spec(self, physics: QuadrotorPhysics) -> specs.Array:
        """(u1..u4), bounded by what the rotors can give under `rotors` actuation (a command
        outside is still taken: the mixer clamps each rotor, as in `btsmc run`); w_i^2 in
        [0, w_max^2]. Unbounded under `ideal` actuation."""
        if not self.mixer.limits:
            return specs.Array((4,), np.float64, name=self.action)
        if self.normalized_actions:
            return specs.BoundedArray((4,), np.float64, -np.ones(4), np.ones(4), name=self.action)
        low, high = self._box()
        return specs.BoundedArray((4,), np.float64, low, high, name=self.action)

    def observation_spec(self, physics: QuadrotorPhysics) -> OrderedDict[str, specs.Array]:
        shapes = {
            **OBSERVATION_SHAPES,
            **({"position_error": (3,)} if self.position else {}),
            **(TRUTH_SHAPES if self.observe_truth else {}),
        }
        return OrderedDict(
            (k, specs.Array(shape, np.float64, name=k)) for k, shape in shapes.items()
        )

    def get_observation(self, physics: QuadrotorPhysics) -> OrderedDict[str, np.ndarray]:
        s, r = self.state, self.reference
        assert s is not None and r is not None, "reset() first"
        x = np.array((s.phi, s.theta, s.psi, s.z))
        dx = np.array((s.phi_rate, s.theta_rate, s.psi_rate, s.z_rate))
        xd, dxd = np.array(r.value), np.array(r.rate)
        out = OrderedDict(
            time=np.array(self.time),
            channels=x,
            channel_rates=dx,
            reference=xd,
            reference_rate=dxd,
            reference_accel=np.array(r.accel),
            error=x - xd,
            error_rate=dx - dxd,
            body_rates=np.array(s.body_rates),
            quaternion=np.array(s.quat_xyzw),
            rotor_speeds=np.array(s.rotor_speeds),
        )
        if self.position is not None:  # a position path: p - p_r [m], world x, y, z
            out["position_error"] = np.subtract(s.position, self.position.point)
        if self.observe_truth:
            tr = self.truth
            assert tr is not None
            tx = np.array((tr.phi, tr.theta, tr.psi, tr.z))
            out["true_channels"] = tx
            out["true_channel_rates"] = np.array(
                (tr.phi_rate, tr.theta_rate, tr.psi_rate, tr.z_rate)
            )
            out["true_error"] = tx - xd
        return out

    def get_reward(self, physics: QuadrotorPhysics) -> float:
        s, r = self.truth, self.reference
        assert s is not None and r is not None
        w = self.reward_weights
        xd = r.value
        e = (s.phi - xd[0], s.theta - xd[1], s.psi - xd[2], s.z - xd[3])
        cost = w[0] * e[0] * e[0] + w[1] * e[1] * e[1] + w[2] * e[2] * e[2] + w[3] * e[3] * e[3]
        return -cost if np.isfinite(cost) else LOST_REWARD

    def get_termination(self, physics: QuadrotorPhysics) -> float | None:
        if physics.lost is not None:
            return 0.0
        if physics.steps >= physics.n_steps:
            return 1.0
        return None
