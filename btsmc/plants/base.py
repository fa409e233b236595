"""The plant interface (docs/architecture.md): reset, then step(rotor speeds squared, disturbance).

Both plants take the same command, w_i^2 [rad^2/s^2] for the four rotors as the mixer gives
it (negative values only under `ideal` actuation, where (u1..u4) act exactly:
docs/model.md#actuation), and the same physical disturbance, and return the same `State`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from btsmc.state import Disturbance, State, Vec4
from btsmc.vehicle import Vehicle


@dataclass(frozen=True, slots=True)
class InitialState:
    """Where a run starts (docs/scenarios.md#initial-state); anything left out is 0.

    Angles [rad], rates [rad/s] (Euler rates), z [m], z_rate [m/s]. x and y start at 0, at rest.
    """

    phi: float = 0.0
    theta: float = 0.0
    psi: float = 0.0
    phi_rate: float = 0.0
    theta_rate: float = 0.0
    psi_rate: float = 0.0
    z: float = 0.0
    z_rate: float = 0.0


class Plant(Protocol):
    """A simulated quadrotor advanced one fixed time step at a time."""

    name: str
    vehicle: Vehicle
    timestep_s: float

    def reset(self, initial: InitialState, rotor_speeds: Vec4) -> State:
        """Put the vehicle at `initial` with the rotors spinning at `rotor_speeds` [rad/s]."""
        ...

    def step(self, omega_sq: Vec4, disturbance: Disturbance) -> State:
        """Hold w_i^2 and the disturbance for one time step (ZOH); return the new state."""
        ...

    @property
    def state(self) -> State:
        """The current state."""
        ...
