"""The dm_control `Physics` of the environment: btsmc's MuJoCo plant on its own MjModel/MjData.

`QuadrotorPhysics` is a `dm_control.mujoco.Physics` wrapping the very `MjData` the project's
`MujocoPlant` steps, so that dm_control's named indexing, rendering and state access see the
vehicle, while each physics step goes through `MujocoPlant.step` exactly as in `btsmc run`:
the held w_i^2 on the rotor actuators and the spin servos, the translational drag (Eq. 5) and the
rotational friction (Eq. 8) as generalised forces, the scenario's disturbance of that step, then
btsmc's health check (a non-finite or runaway state ends the episode: the vehicle is lost).
With `sensors:` in the scenario, the sensors and the estimator run at every physics step as in
`btsmc run` (`sensed_state`, docs/sensing.md); with `wind:`, the wind of each step goes into the
drag as in `btsmc run` (docs/wind.md).

dm_control's own `step` would call `mj_step` n times with nothing in between; here `step(n)` is
n plant steps, each with its own disturbance value (noise draws one value per physics step, so
the draws match `btsmc run`'s one for one).
"""

from __future__ import annotations

from typing import Any

from dm_control import mujoco as dm_mujoco
from dm_control.mujoco import wrapper

from btsmc.health import HealthError, check_state
from btsmc.plants.mujoco_plant import MujocoPlant
from btsmc.sensing.pipeline import Sensing
from btsmc.signals import DisturbanceSet
from btsmc.state import NO_DISTURBANCE, Disturbance, State, Vec4
from btsmc.wind.field import WindField


class QuadrotorPhysics(dm_mujoco.Physics):
    """dm_control Physics over a `MujocoPlant`; `step(n)` is n plant steps (ZOH command).

    Build it with `QuadrotorPhysics.over(plant, n_steps)`. Between episodes the task calls
    `start_episode`, which resets the plant (dm_control's `reset`/`after_reset` do nothing more:
    the plant's reset puts every field of MjData where `btsmc run` puts it).
    """

    plant: MujocoPlant
    n_steps: int
    """physics steps in an episode: round(duration / timestep)"""
    steps: int
    """physics steps done in this episode"""
    lost: str | None
    """why the vehicle was lost (btsmc's health check), or None"""
    command: Vec4
    """w_i^2 [rad^2/s^2] held over the next steps"""

    sensing: Sensing | None
    """the scenario's sensors and estimator, or None (the truth is what a controller sees)"""
    wind: WindField | None
    """the scenario's wind on the drag (docs/wind.md), or None: still air"""

    @classmethod
    def over(
        cls,
        plant: MujocoPlant,
        n_steps: int,
        sensing: Sensing | None = None,
        wind: WindField | None = None,
    ) -> QuadrotorPhysics:
        """The Physics of `plant`'s MjModel and MjData (shared, not copied); `sensing`: the
        scenario's sensors and estimator, `wind`: its wind (btsmc.loop.build's `rig.sensing`
        and `rig.wind`)."""
        physics = cls(wrapper.MjData(plant.data))
        physics.sensing = sensing
        physics.wind = wind
        physics._sensed_step = -1
        physics._seen = None
        physics.plant = plant
        physics.n_steps = n_steps
        physics.steps = 0
        physics.lost = None
        physics.command = (0.0, 0.0, 0.0, 0.0)
        physics._disturbances = None
        return physics

    def start_episode(
        self, initial: Any, rotor_speeds: Vec4, disturbances: DisturbanceSet
    ) -> State:
        """Reset the plant to `initial` with the rotors at `rotor_speeds` [rad/s] and the
        disturbances to their first draw; return the first state."""
        disturbances.reset()
        self._disturbances = None if disturbances.empty else disturbances
        self.steps = 0
        self.lost = None
        self.command = (0.0, 0.0, 0.0, 0.0)
        if self.sensing is not None:
            self.sensing.reset()
        if self.wind is not None:
            self.wind.reset()
        self._sensed_step = -1
        return self.plant.reset(initial, rotor_speeds)

    def sensed_state(self) -> State:
        """What a controller sees now: the estimate with sensors (the sensing of this physics
        step run once, as `btsmc run` runs it before the control step), else the truth."""
        if self.sensing is None:
            return self.plant.state
        self._sense()
        assert self._seen is not None
        return self._seen

    def _sense(self) -> None:
        n = self.steps
        if self._sensed_step != n and self.sensing is not None:
            seen = self.sensing(n, self.plant.state)
            if seen is not None:
                self._seen = seen
            self._sensed_step = n

    def step(self, nstep: int = 1) -> None:
        """Advance `nstep` physics steps (fewer at the end of the episode, none once lost)."""
        plant_step = self.plant.step
        dt = self.plant.timestep_s
        disturbances = self._disturbances
        dist: Disturbance = NO_DISTURBANCE
        command = self.command
        wind = self.wind
        for _ in range(nstep):
            n = self.steps
            if n >= self.n_steps or self.lost is not None:
                return
            if disturbances is not None:
                dist = disturbances(n * dt)
            if wind is not None:  # the air's velocity of this step, as btsmc/loop.py adds it
                dist = Disturbance(dist[0], dist[1], wind(n * dt))
            if self.sensing is not None:
                self._sense()
            self.steps = n + 1
            try:
                check_state(plant_step(command, dist))
            except HealthError as exc:
                self.lost = str(exc)

    def reset(self, keyframe_id: int | None = None) -> None:
        """Nothing: `start_episode` resets through the plant."""

    def after_reset(self) -> None:
        """Nothing: the plant's reset ran `mj_forward` already."""

    @property
    def vehicle_state(self) -> State:
        """btsmc's `State` of the vehicle now."""
        return self.plant.state

    @property
    def elapsed_s(self) -> float:
        """Episode time [s]: steps * timestep, the `t` `btsmc run` gives the controller."""
        return self.steps * self.plant.timestep_s
