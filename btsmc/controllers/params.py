"""Controller parameters: validated once when the scenario loads, per channel where they vary.

A per-channel parameter is written in a scenario as a plain number (all four channels) or as a
mapping naming some channels (the others keep their defaults): docs/scenarios.md#controller-params.
"""

from __future__ import annotations

from typing import Any, ClassVar, Generic, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, PrivateAttr, model_validator

from btsmc import CHANNELS
from btsmc.dynamics import YawConvention

T = TypeVar("T")

STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


class Channels(BaseModel, Generic[T]):
    """One value per channel: phi, theta, psi (attitude) and z (height)."""

    model_config = STRICT

    phi: T
    theta: T
    psi: T
    z: T

    @classmethod
    def all(cls, value: Any) -> Channels[Any]:
        """The same value on all four channels."""
        return cls(phi=value, theta=value, psi=value, z=value)

    def as_tuple(self) -> tuple[T, T, T, T]:
        """The values in CHANNELS order."""
        return (self.phi, self.theta, self.psi, self.z)


def _is_channels(annotation: Any) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, Channels)


class ControllerParams(BaseModel):
    """Parameters every controller has. Subclasses add their own fields; a field typed
    `Channels[...]` accepts a number or a partial channel mapping."""

    model_config = STRICT

    yaw_convention: YawConvention = YawConvention.TORQUE
    """what u4 means: `torque` (N m, b3 = 1/J_z) or `paper` (b3 = C_d/J_z), docs/model.md"""
    tuning: Literal["paper", "rotors"] | None = None
    """which defaults the parameters not written take: `paper` (Section 4's, realisable only
    with ideal actuation) or `rotors` (ours, realisable within the rotor limits,
    `ROTORS_TUNING`); unset: `rotors` under `rotors` actuation, else `paper`"""

    ROTORS_TUNING: ClassVar[dict[str, Any]] = {}
    """the defaults that the `rotors` tuning changes, as a scenario writes them"""

    _partial: dict[str, tuple[str, ...]] = PrivateAttr(default_factory=dict)
    """the per-channel parameters written as a partial mapping, and the channels written (the
    others follow the tuning's defaults, `for_actuation`)"""

    @model_validator(mode="wrap")
    @classmethod
    def _expand_channels(cls, data: Any, handler: Any) -> Any:
        partial: dict[str, tuple[str, ...]] = {}
        if isinstance(data, dict):
            out = dict(data)
            for name, field in cls.model_fields.items():
                key = field.alias or name  # e.g. BTSMC's `lambda`, a Python keyword
                if key not in out or not _is_channels(field.annotation):
                    continue
                raw = out[key]
                if isinstance(raw, bool):
                    continue  # let the field's own type reject it
                if isinstance(raw, int | float):
                    out[key] = {c: raw for c in CHANNELS}
                elif isinstance(raw, dict) and isinstance(field.default, Channels):
                    out[key] = {**field.default.model_dump(), **raw}
                    partial[key] = tuple(c for c in CHANNELS if c in raw)
            data = out
        result = handler(data)
        if partial:
            result._partial = partial
        return result

    @classmethod
    def file_keys(cls) -> frozenset[str]:
        """The parameter names as a scenario file writes them (`lambda` for the field `lam`)."""
        return frozenset(f.alias or n for n, f in cls.model_fields.items())

    def resolved(self) -> dict[str, Any]:
        """Every parameter with its value, for logs and reports."""
        return self.model_dump(mode="json")

    def for_actuation(self, actuation: str) -> ControllerParams:
        """These parameters with the tuning resolved for `actuation` (`rotors` or `ideal`):
        under the `rotors` tuning every parameter the scenario did not write takes its
        ROTORS_TUNING value. Unchanged (the same object) under the `paper` tuning."""
        tuning = self.tuning or ("rotors" if actuation == "rotors" else "paper")
        if tuning == "paper" or not self.ROTORS_TUNING:
            return self if self.tuning == tuning else self.model_copy(update={"tuning": tuning})
        written = self.model_dump(mode="python", by_alias=True, include=self.model_fields_set)
        data = {**self.ROTORS_TUNING, **written, "tuning": "rotors"}
        for key, channels in self._partial.items():  # the channels not written: the tuning's
            if key in self.ROTORS_TUNING:
                data[key] = {
                    **{c: self.ROTORS_TUNING[key] for c in CHANNELS},
                    **{c: written[key][c] for c in channels},
                }
        return type(self).model_validate(data)
