"""A loaded scenario: the validated file, what a run needs from it, and `derive` to change it.

`Scenario.derive(**changes)` is the one way to make a changed scenario (a shorter run, another
plant, a sweep case): the changed mapping is validated again like a file, and its text is written
anew, so that every log's metadata describes the run that happened.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

import yaml

from btsmc import CHANNELS
from btsmc.controllers.params import ControllerParams
from btsmc.envelope import LimitsSpec
from btsmc.plants.base import InitialState
from btsmc.scenario.paths import delete_path, set_path
from btsmc.scenario.spec import PulseDist, ScenarioSpec, SineDist, StepDist
from btsmc.signals import Constant, DisturbanceSet, Push, ReferenceSet
from btsmc.trajectories.spec import Path as PositionPath
from btsmc.vehicle import DEFAULT_MODEL, PROJECT_ROOT
from btsmc.wind.field import WindField, gust_rows, wind_row


class Scenario:
    """A validated scenario, ready to run.

    `spec` is the validated file, `data` the mapping it was validated from (plain YAML types),
    `text` the file's text (or, for a derived scenario, the YAML of `data`), `controller_params`
    the controller's validated parameters.
    """

    from_document: ClassVar[Callable[..., Scenario] | None] = None
    """how `derive` validates a changed mapping again, as a file is validated:
    btsmc/scenario/load.py's `scenario_from_document(doc, file, path, text)`, set when that
    module loads (it builds Scenarios, so this module does not import it)"""

    def __init__(
        self,
        spec: ScenarioSpec,
        path: Path | None,
        text: str,
        params: ControllerParams,
        data: dict[str, Any] | None = None,
    ):
        self.spec = spec
        self.path = path
        self.text = text
        self.controller_params = params
        self.data: dict[str, Any] = (
            data if data is not None else spec.model_dump(by_alias=True, exclude_defaults=True)
        )

    # --- changing it ---------------------------------------------------------------------------

    def derive(self, **changes: Any) -> Scenario:
        """This scenario with fields changed by dotted path, validated again like a file.

        `scenario.derive(duration=0.5)`, `scenario.derive(**{"controller.params.k": 10})`; a
        value of None removes the field (its default applies). No change gives `self`. Raises
        ScenarioError (bad input) when the changed scenario is not valid.
        """
        data = copy.deepcopy(self.data)
        for key, value in changes.items():
            if value is None:
                delete_path(data, key)
            else:
                set_path(data, key, value)
        if data == self.data:
            return self
        from btsmc.yaml_source import YamlDocument

        validate = type(self).from_document
        if validate is None:  # only if btsmc.scenario.load was never imported
            raise RuntimeError("Scenario.derive needs btsmc.scenario.load")

        origin = str(self.path) if self.path is not None else self.name
        said = ", ".join(f"{k}={v!r}" for k, v in changes.items())
        # a scenario derived from a derived one keeps the earlier changes' lines
        earlier = [ln for ln in self.text.splitlines() if ln.startswith("# derived from ")]
        header = "".join(f"{ln}\n" for ln in earlier) + f"# derived from {origin}: {said}\n"
        text = header + yaml.safe_dump(data, sort_keys=False)
        return validate(YamlDocument(data), origin, self.path, text)

    def with_overrides(
        self,
        plant: str | None = None,
        actuation: str | None = None,
        controller: str | None = None,
    ) -> Scenario:
        """The same scenario with the CLI's --plant, --actuation, --controller applied.

        A different controller keeps only the parameters the new controller has."""
        changes: dict[str, Any] = {}
        if plant is not None:
            changes["plant"] = plant
        if actuation is not None:
            changes["actuation"] = actuation
        if controller is not None and controller != self.controller:
            from btsmc.controllers import resolve_controller

            names = resolve_controller(controller).Params.file_keys()
            kept = {k: v for k, v in self.spec.controller.params.items() if k in names}
            changes["controller"] = {"type": controller, **({"params": kept} if kept else {})}
        return self.derive(**changes)

    # --- names a reader looks for --------------------------------------------------------------

    @property
    def name(self) -> str:
        """The scenario's `name` (it names the run and its log file)."""
        return self.spec.name

    @property
    def plant(self) -> str:
        """The plant it flies on: 'mujoco' or 'analytic' (`plant`)."""
        return self.spec.plant

    @property
    def actuation(self) -> str:
        """'rotors' (within the rotor limits) or 'ideal' (`actuation`)."""
        return self.spec.actuation

    @property
    def controller(self) -> str:
        """The controller's type as the file names it (`controller.type`)."""
        return self.spec.controller.type

    @property
    def duration_s(self) -> float:
        """The run's duration [s] (`duration`)."""
        return self.spec.duration

    @property
    def timestep_s(self) -> float:
        """The physics step [s] (`timestep`)."""
        return self.spec.timestep

    @property
    def control_period_s(self) -> float:
        """The control period [s] (`control_period`, default the physics step)."""
        return self.spec.control_period or self.spec.timestep

    @property
    def control_substeps(self) -> int:
        """Physics steps per control step (a whole number, checked at load)."""
        return round(self.control_period_s / self.timestep_s)

    @property
    def n_steps(self) -> int:
        """Physics steps in the run: round(duration / timestep)."""
        return round(self.duration_s / self.timestep_s)

    @property
    def seed(self) -> int:
        """The seed of every random draw of the run (`seed`)."""
        return self.spec.seed

    @property
    def model_path(self) -> Path:
        """The MJCF file (`model`, relative to the scenario file; default the bundled one)."""
        if self.spec.model is None:
            return DEFAULT_MODEL
        base = self.path.parent if self.path is not None else Path.cwd()
        return (base / self.spec.model).resolve()

    @property
    def log_dir(self) -> Path:
        """Where logs go when the CLI names no --log-dir: `log.dir` or the project's logs/."""
        if self.spec.log.dir is None:
            return PROJECT_ROOT / "logs"
        base = self.path.parent if self.path is not None else Path.cwd()
        return (base / self.spec.log.dir).resolve()

    @property
    def log_substeps(self) -> int:
        """Control steps per logged sample: one in round(control rate / log.rate), at least 1
        (log.rate left out: 1000 Hz; null: every control step)."""
        if self.spec.log.rate is None:
            return 1
        return max(1, round(1.0 / (self.spec.log.rate * self.control_period_s)))

    @property
    def log_compression(self) -> str | None:
        """The MCAP chunk compression for McapLog: None, 'lz4' or 'zstd' (log.compression)."""
        kind = self.spec.log.compression
        return None if kind == "none" else kind

    @property
    def limits(self) -> LimitsSpec:
        """The flight envelope's bounds (`limits:`)."""
        return self.spec.limits

    @property
    def allocation(self) -> str:
        """The mixer's allocation rule under rotor limits (`mixer.allocation`)."""
        return self.spec.mixer.allocation

    # --- the run's parts -----------------------------------------------------------------------

    def initial_state(self) -> InitialState:
        """The state at t = 0 (`initial_state`; what it leaves out is 0)."""
        return self.spec.initial_state.value()

    def references(self) -> ReferenceSet:
        """The four reference signals, phi, theta, psi [rad] and z [m] (`references`)."""
        refs = self.spec.references
        return ReferenceSet(
            {
                # a channel the position loop sets (references.position): 0 until it does
                c: getattr(refs, c).signal() if hasattr(refs, c) else Constant(0.0)
                for c in CHANNELS
            }
        )

    @property
    def position_path(self) -> PositionPath | None:
        """The position path (`references.position`), or None: no position loop. Planned once
        (a waypoint path's minimum-snap solve), when the scenario loads."""
        if not hasattr(self, "_position_path"):
            position = getattr(self.spec.references, "position", None)
            self._position_path = None if position is None else position.path()
        return self._position_path

    def disturbances(self) -> DisturbanceSet:
        """The summed disturbances (`disturbances`): torques [N m] and the z force [N]."""
        pushes = []
        for d in self.spec.disturbances:
            end = d.end if d.end is not None else math.inf
            kw: dict[str, float] = {}
            if isinstance(d, StepDist | PulseDist):
                kw["magnitude"] = d.magnitude
            elif isinstance(d, SineDist):
                kw.update(amplitude=d.amplitude, omega=d.omega, phase=d.phase)
            else:
                kw["std"] = d.std
            pushes.append(Push(channel=d.channel, kind=d.type, start=d.start, end=end, **kw))
        return DisturbanceSet(pushes, self.seed)

    def wind(self) -> WindField | None:
        """The wind on the drag (`wind:`, docs/wind.md) at the initial altitude, from the seed's
        own stream; None when the file has no `wind:` block (still air, the old code path)."""
        spec = self.spec.wind
        if spec is None:
            return None
        row = wind_row(spec, self.timestep_s, self.initial_state().z)
        return WindField(row, gust_rows(spec), self.seed)
