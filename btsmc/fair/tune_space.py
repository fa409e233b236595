"""The search space of one controller: its dimensions, checked against its own Params model.

A dimension is a controller parameter as a scenario's `controller.params` writes it (`k`, or
`lambda` for BTSMC's field `lam`): one value for all four channels (`k`), or one channel's
(`k.z`; the other channels keep their defaults, docs/scenarios.md#controller-params). A space
entry is `{low, high, log}` (a number drawn from [low, high], log-uniformly with `log`),
`{choices: [...]}` (one of them), or a plain value (fixed, not tuned). Both bounds and every
choice are validated by the controller's own Params model, so a space the field refuses is bad
input before any trial runs. With no space for a controller, every number field with a
numeric default is tuned (`default_space`, docs/tuning.md#the-search-space).
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from annotated_types import Ge, Gt, Le, Lt
from optuna.distributions import (
    BaseDistribution,
    CategoricalDistribution,
    FloatDistribution,
    IntDistribution,
)
from pydantic import ValidationError

from btsmc import CHANNELS
from btsmc.controllers.params import Channels, ControllerParams

DEFAULT_SPAN = 10.0
"""the default range of a parameter: its default value divided and multiplied by this, drawn
log-uniformly, within the field's own bounds (`default_space`)"""

BASE_FIELDS = frozenset(ControllerParams.model_fields)
"""the fields every controller has (`yaw_convention`, `tuning`): never tuned by default"""

ENTRY_KEYS = frozenset({"low", "high", "log", "choices"})


class SpaceError(ValueError):
    """A space entry that cannot be tuned: `where` is its key path under `space.<controller>`."""

    def __init__(self, where: tuple[str | int, ...], message: str) -> None:
        super().__init__(message)
        self.where = where
        self.message = message


@dataclass(frozen=True)
class Dimension:
    """One tuned parameter: the Optuna name (`k`, `k.z`), the file key, the channel (None: all
    four) and the distribution it is drawn from."""

    name: str
    key: str
    channel: str | None
    distribution: BaseDistribution


@dataclass(frozen=True)
class Space:
    """A controller's search space: the tuned dimensions and the fixed values (by name)."""

    controller: str
    dimensions: tuple[Dimension, ...]
    fixed: Mapping[str, Any] = field(default_factory=dict)

    def params(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """The scenario `controller.params` mapping of the fixed values and `values` (by
        dimension name): a whole field first, then its channels."""
        items = [*self.fixed.items(), *((d.name, values[d.name]) for d in self.dimensions)]
        items.sort(key=lambda kv: "." in kv[0])
        out: dict[str, Any] = {}
        for name, value in items:
            key, _, channel = name.partition(".")
            if not channel:
                out[key] = value
                continue
            current = out.get(key)
            per = dict(current) if isinstance(current, dict) else {}
            if current is not None and not isinstance(current, dict):
                per = dict.fromkeys(CHANNELS, current)
            per[channel] = value
            out[key] = per
        return out


@dataclass(frozen=True)
class FieldInfo:
    """What tuning needs of one Params field: its file key, whether it is per channel, its
    value type (float, int, or None when not a number) and its bounds."""

    key: str
    name: str
    per_channel: bool
    number: type | None
    lower: float | None
    lower_open: bool
    upper: float | None
    upper_open: bool
    optional: bool


def _unwrap(annotation: Any) -> tuple[Any, list[Any], bool]:
    """(the bare type, its metadata, optional?) of an annotation such as
    `Annotated[float, Field(gt=0)] | None`."""
    optional = False
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        optional = len(args) < len(typing.get_args(annotation))
        annotation = args[0] if len(args) == 1 else annotation
    metadata: list[Any] = []
    if typing.get_origin(annotation) is typing.Annotated:
        annotation, *extra = typing.get_args(annotation)
        for m in extra:
            metadata.extend(getattr(m, "metadata", [m]))
    return annotation, metadata, optional


def field_infos(params_cls: type[ControllerParams]) -> dict[str, FieldInfo]:
    """Every parameter of `params_cls` but the base fields, by file key."""
    out = {}
    for name, info in params_cls.model_fields.items():
        if name in BASE_FIELDS:
            continue
        key = info.alias or name
        annotation, metadata = info.annotation, list(info.metadata)
        per_channel = isinstance(annotation, type) and issubclass(annotation, Channels)
        if per_channel:
            inner = annotation.model_fields["phi"]  # type: ignore[union-attr]
            annotation, metadata = inner.annotation, list(inner.metadata)
        bare, more, optional = _unwrap(annotation)
        metadata += more
        number = bare if bare in (float, int) else None
        lower = upper = None
        lower_open = upper_open = False
        for m in metadata:
            if isinstance(m, Ge):
                lower = float(m.ge)  # type: ignore[arg-type]
            elif isinstance(m, Gt):
                lower, lower_open = float(m.gt), True  # type: ignore[arg-type]
            elif isinstance(m, Le):
                upper = float(m.le)  # type: ignore[arg-type]
            elif isinstance(m, Lt):
                upper, upper_open = float(m.lt), True  # type: ignore[arg-type]
        out[key] = FieldInfo(
            key, name, per_channel, number, lower, lower_open, upper, upper_open, optional
        )
    return out


def _defaults(
    params_cls: type[ControllerParams], info: FieldInfo, actuations: Iterable[str]
) -> list[float]:
    """The field's default values (every channel) under each actuation's tuning."""
    values: list[float] = []
    for actuation in sorted(set(actuations)):
        value = getattr(params_cls().for_actuation(actuation), info.name)
        parts = value.as_tuple() if isinstance(value, Channels) else (value,)
        for v in parts:
            if isinstance(v, int | float) and not isinstance(v, bool):
                values.append(float(v))
    return values


def default_range(info: FieldInfo, defaults: Sequence[float]) -> tuple[float, float, bool] | None:
    """(low, high, log) around the field's defaults: [min / DEFAULT_SPAN, max * DEFAULT_SPAN]
    log-uniform (a default of 0: [0, 1] uniform), inside the field's own bounds; None when
    the field is not a number or has no numeric default."""
    if info.number is None or not defaults:
        return None
    lo_v, hi_v = min(defaults), max(defaults)
    if lo_v > 0.0:
        low, high, log = lo_v / DEFAULT_SPAN, hi_v * DEFAULT_SPAN, True
    else:
        low, high, log = lo_v, max(hi_v * DEFAULT_SPAN, 1.0), False
    if info.lower is not None and low <= info.lower:
        low = info.lower + (0.1 * (lo_v - info.lower) if info.lower_open else 0.0)
    if info.upper is not None and high >= info.upper:
        high = info.upper - (0.1 * (info.upper - hi_v) if info.upper_open else 0.0)
    if info.number is int:
        low, high = float(max(math.ceil(low), 1 if log else 0)), float(math.floor(high))
    if not high > low:
        return None
    return low, high, log


def _distribution(
    info: FieldInfo, low: float, high: float, log: bool, where: tuple[str | int, ...]
) -> BaseDistribution:
    if info.number is int:
        if low != int(low) or high != int(high):
            raise SpaceError(where, f"{info.key} is a whole number: low and high must be too")
        return IntDistribution(int(low), int(high), log=log)
    return FloatDistribution(float(low), float(high), log=log)


def default_space(
    controller: str, params_cls: type[ControllerParams], actuations: Iterable[str]
) -> Space:
    """Every number field with a numeric default, one value for all channels, on its
    `default_range` (the defaults of the tuning each training actuation resolves to)."""
    actuations = tuple(actuations)
    dims = []
    for key, info in field_infos(params_cls).items():
        found = default_range(info, _defaults(params_cls, info, actuations))
        if found is not None:
            dims.append(Dimension(key, key, None, _distribution(info, *found, (key,))))
    return Space(controller, tuple(dims))


def build_space(
    controller: str,
    params_cls: type[ControllerParams],
    entries: Mapping[str, Any] | None,
    actuations: Iterable[str],
) -> Space:
    """The space of `controller`: its file entries (None: `default_space`), each checked by
    `params_cls`; SpaceError (where, what) on an entry that cannot be tuned, ValueError when
    nothing is left to tune."""
    actuations = tuple(actuations)
    if entries is None:
        space = default_space(controller, params_cls, actuations)
    else:
        infos = field_infos(params_cls)
        dims: list[Dimension] = []
        fixed: dict[str, Any] = {}
        for name, entry in entries.items():
            where = (name,)
            info, channel = _field_of(name, infos)
            if isinstance(entry, dict):
                dims.append(_dimension(name, info, channel, entry, params_cls, actuations))
            else:
                _check_value(params_cls, info, channel, entry, where, "the fixed value")
                fixed[name] = entry
        space = Space(controller, tuple(dims), fixed)
    if not space.dimensions:
        raise ValueError(
            f"{controller} has no tunable parameter (a number field with a numeric default, "
            "or a space entry with low/high or choices)"
        )
    return space


def _field_of(name: str, infos: Mapping[str, FieldInfo]) -> tuple[FieldInfo, str | None]:
    key, _, channel = name.partition(".")
    if key not in infos:
        raise SpaceError(
            (name,), f"unknown parameter {key!r} (expected one of: {', '.join(infos)})"
        )
    info = infos[key]
    if channel:
        if not info.per_channel:
            raise SpaceError((name,), f"{key!r} is one value, not per channel")
        if channel not in CHANNELS:
            raise SpaceError(
                (name,), f"unknown channel {channel!r} (expected one of: {', '.join(CHANNELS)})"
            )
    return info, channel or None


def _dimension(
    name: str,
    info: FieldInfo,
    channel: str | None,
    entry: Mapping[str, Any],
    params_cls: type[ControllerParams],
    actuations: tuple[str, ...],
) -> Dimension:
    where = (name,)
    unknown = sorted(set(entry) - ENTRY_KEYS)
    if unknown:
        raise SpaceError(
            (name, unknown[0]),
            f"unknown key {unknown[0]!r} (expected: low, high, log, or choices)",
        )
    if "choices" in entry:
        choices = entry["choices"]
        if set(entry) != {"choices"}:
            raise SpaceError(where, "choices cannot go with low, high or log")
        if not isinstance(choices, list) or not choices:
            raise SpaceError((name, "choices"), "must be a non-empty list")
        for i, c in enumerate(choices):
            if c is not None and not isinstance(c, bool | int | float | str):
                raise SpaceError((name, "choices", i), "must be a number, a string or a bool")
            _check_value(params_cls, info, channel, c, (name, "choices", i), "the choice")
        return Dimension(name, info.key, channel, CategoricalDistribution(choices))
    if info.number is None:
        raise SpaceError(where, f"{info.key!r} is not a number: tune it with choices")
    found = default_range(info, _defaults(params_cls, info, actuations))
    log = entry.get("log", found[2] if found is not None and "low" not in entry else False)
    if not isinstance(log, bool):
        raise SpaceError((name, "log"), "must be true or false")
    bounds = {}
    for i, side in enumerate(("low", "high")):
        value = entry.get(side, found[i] if found is not None else None)
        if value is None:
            raise SpaceError((name, side), "missing (the field has no default range)")
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise SpaceError((name, side), f"must be a finite number, not {value!r}")
        _check_value(params_cls, info, channel, value, (name, side), f"the bound {value!r}")
        bounds[side] = float(value)
    if not bounds["high"] > bounds["low"]:
        raise SpaceError(
            where, f"high ({bounds['high']:g}) must be greater than low ({bounds['low']:g})"
        )
    if log and bounds["low"] <= 0.0:
        raise SpaceError((name, "low"), f"must be > 0 with log: true, not {bounds['low']:g}")
    return Dimension(
        name, info.key, channel, _distribution(info, bounds["low"], bounds["high"], log, where)
    )


def _check_value(
    params_cls: type[ControllerParams],
    info: FieldInfo,
    channel: str | None,
    value: Any,
    where: tuple[str | int, ...],
    what: str,
) -> None:
    """`value` on its own, through the controller's Params model: SpaceError when the field
    itself refuses it (a condition across fields is checked per trial, docs/tuning.md)."""
    if info.number is int and isinstance(value, float) and value == int(value):
        value = int(value)
    if info.number is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    raw = {info.key: {channel: value} if channel else value}
    try:
        params_cls.model_validate(raw)
    except ValidationError as exc:
        for err in exc.errors(include_url=False):
            if err["loc"] and err["loc"][0] in (info.key, info.name):
                raise SpaceError(
                    where, f"{what} is refused by the parameter {info.key!r}: {err['msg']}"
                ) from None
