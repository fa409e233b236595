"""The position loop as the per-case loop runs it: the path, the yaw reference and the gains
around `position_law` (docs/trajectories.md#the-position-loop).

`PositionLoop(t, state)` gives the Reference the inner controller tracks (`inner_reference`):
phi_d, theta_d from `position_law`, psi_d from the scenario's psi reference, z_d from the path's
z, each with its rate and acceleration. At a `rate` slower than the control rate `position_law`
runs every `substeps` control steps and its phi_d, theta_d (with their derivatives) are held in
between; psi_d and z_d follow their references at every control step.
"""

from __future__ import annotations

from btsmc.position.law import (
    MEMORY_COLS,
    V_G,
    V_KFD_X,
    V_MASS,
    VEHICLE_COLS,
    AttitudeReference,
    inner_reference,
    position_law,
)
from btsmc.position.spec import PositionControllerSpec
from btsmc.signals import Signal
from btsmc.state import Reference, State
from btsmc.trajectories.paths import path_at
from btsmc.trajectories.spec import Path
from btsmc.vehicle import Vehicle

_new = tuple.__new__


def vehicle_row(v: Vehicle) -> tuple[float, ...]:
    """The vehicle's constants as the row `position_law` reads (VEHICLE_COLS floats)."""
    row = [0.0] * VEHICLE_COLS
    row[V_MASS] = v.mass_kg
    row[V_KFD_X : V_KFD_X + 3] = v.translational_drag
    row[V_G] = v.gravity_m_s2
    return tuple(row)


def substeps_of(spec: PositionControllerSpec, control_period_s: float) -> int:
    """Control steps per position-loop step: round(control rate / rate), at least 1."""
    if spec.rate is None:
        return 1
    return max(1, round(1.0 / (spec.rate * control_period_s)))


class PositionLoop:
    """The outer loop of one run: `reset()`, then `__call__(t, state) -> Reference` every
    control step; `point` is the path's point [m] at the last call's t (the held Reference aside)."""

    def __init__(
        self,
        path: Path,
        psi: Signal,
        spec: PositionControllerSpec,
        vehicle: Vehicle,
        control_period_s: float,
    ) -> None:
        self.path = path
        self.spec = spec
        self.substeps = substeps_of(spec, control_period_s)
        self.period_s = control_period_s * self.substeps
        # plain floats and lists for the per-step Python path (the batch takes the arrays)
        self._row = tuple(path.row.tolist())
        self._coeffs = path.coeffs.tolist()
        self._psi = psi.law()
        self._gains = spec.params.row()
        self._vehicle = vehicle_row(vehicle)
        self.reset()

    def reset(self) -> None:
        """Before a run: the integrals to 0, level flight held."""
        self._memory = [0.0] * MEMORY_COLS
        self._count = 0
        self._held: AttitudeReference = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self.point: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __call__(self, t: float, state: State) -> Reference:
        count = self._count
        self._count = count + 1
        p = path_at(self._row, self._coeffs, t)
        self.point = (p[0], p[1], p[2])
        psi = self._psi(t)
        if count % self.substeps == 0:  # else the last phi_d, theta_d held
            self._held = position_law(
                self._gains,
                self._vehicle,
                self._memory,
                self.period_s,
                state.position,
                state.velocity,
                p,
                psi[0],
                psi[1],
                psi[2],
            )
        return _new(Reference, inner_reference(self._held, p, psi))

    def reference_at(
        self, t: float, held: AttitudeReference
    ) -> tuple[Reference, tuple[float, float, float]]:
        """The Reference `__call__` gives at t [s] with `held` the position law's output then,
        and the path's point [m] (`point`): the compiled engine's log rebuilds the loop's
        samples with it (btsmc/single/extras.py)."""
        p = path_at(self._row, self._coeffs, t)
        return _new(Reference, inner_reference(held, p, self._psi(t))), (p[0], p[1], p[2])


def position_loop(scenario: object, vehicle: Vehicle) -> PositionLoop | None:
    """The scenario's position loop around the controller whose nominal vehicle is `vehicle`,
    or None when it gives no `references.position`."""
    path = scenario.position_path  # type: ignore[attr-defined]
    if path is None:
        return None
    spec = scenario.spec  # type: ignore[attr-defined]
    return PositionLoop(
        path,
        spec.references.psi.signal(),
        spec.position_controller,
        vehicle,
        scenario.control_period_s,  # type: ignore[attr-defined]
    )


PATH_SAMPLE_HZ = 20.0
"""how densely `sampled_path` samples a path for the 3-D view [Hz of simulated time]"""


def sampled_path(path: Path | None, duration_s: float) -> tuple[tuple[float, float, float], ...]:
    """The path's points [m] from 0 to `duration_s` at PATH_SAMPLE_HZ (the 3-D view's line),
    or () for no path."""
    if path is None:
        return ()
    n = max(2, int(duration_s * PATH_SAMPLE_HZ) + 1)
    return tuple(path.position(duration_s * i / (n - 1)) for i in range(n))
