"""Where a scenario's `controller.type` comes from: a built-in, an entry point, or a module path.

`resolve(name)` looks in this order (docs/controllers.md):

1. a built-in controller registered in `btsmc.registry.CONTROLLERS` (`btsmc`, `smc`, `pid`);
2. `"package.module:ClassName"`: the module is imported (it must be importable: installed, or on
   `PYTHONPATH`) and the class read from it (`ClassName` may be dotted, `Outer.Inner`);
3. a name registered under the entry-point group `btsmc.controllers` by an installed
   distribution (`[project.entry-points."btsmc.controllers"]` in its pyproject.toml).

The class must keep the controller contract: a subclass of `btsmc.Controller` with a `Params`
class (a `btsmc.ControllerParams` subclass), `reset` and `__call__` implemented, and
constructible as `(params, model, control_period_s)`. Resolution happens when a scenario loads,
so a pool or Dask worker that loads the scenario resolves the type again on its side: the class
must be importable there too. A resolved class is cached per process.

A module that does not import raises `ImportError`, a class that breaks the contract
`TypeError`, an unknown name `UnknownName` (a KeyError), each with one line that names it; the
scenario loader turns them into a bad-input error at `controller.type` (exit 2).
"""

from __future__ import annotations

import importlib
import inspect
from importlib import metadata
from pathlib import Path

from btsmc.controllers.base import Controller
from btsmc.controllers.params import ControllerParams
from btsmc.errors import one_line
from btsmc.registry import CONTROLLERS, UnknownName

ENTRY_POINT_GROUP = "btsmc.controllers"
"""the entry-point group an outside package registers its controllers under"""

_CACHE: dict[str, type[Controller]] = {}
_PROBED: set[tuple[str, str, str, float]] = set()


def resolve(name: str) -> type[Controller]:
    """The controller class `name` stands for (see the module's docstring for the order)."""
    if name in CONTROLLERS:
        return CONTROLLERS.get(name)
    cached = _CACHE.get(name)
    if cached is not None:
        return cached
    if ":" in name:
        cls = _from_path(name)
    else:
        points = _entry_points()
        if name not in points:
            choices = (*CONTROLLERS.names(), *sorted(points))
            raise UnknownName("controller", name, choices) from None
        cls = _from_entry_point(points[name])
    _CACHE[name] = cls
    return cls


def is_builtin(name: str) -> bool:
    return name in CONTROLLERS


def entry_point_names() -> tuple[str, ...]:
    """The controller names installed distributions register under ENTRY_POINT_GROUP."""
    return tuple(sorted(_entry_points()))


def clear_cache() -> None:
    """Forget the resolved classes (a test that installs or removes an entry point)."""
    _CACHE.clear()
    _PROBED.clear()


def check_contract(cls: object, name: str) -> type[Controller]:
    """`cls` if it keeps the controller contract, else TypeError naming what it breaks."""
    if not isinstance(cls, type) or not issubclass(cls, Controller):
        what = f"the class {cls.__name__!r}" if isinstance(cls, type) else type(cls).__name__
        raise TypeError(
            one_line(
                f"{name!r} is {what}, not a subclass of btsmc.Controller (docs/controllers.md)"
            )
        )
    params = getattr(cls, "Params", None)
    if not isinstance(params, type) or not issubclass(params, ControllerParams):
        raise TypeError(
            f"{name!r}: {cls.__name__}.Params must be a subclass of btsmc.ControllerParams"
        )
    if inspect.isabstract(cls):
        missing = ", ".join(sorted(getattr(cls, "__abstractmethods__", ())))
        raise TypeError(f"{name!r}: {cls.__name__} does not implement {missing}")
    try:
        inspect.signature(cls).bind(None, None, None)
    except TypeError:
        raise TypeError(
            f"{name!r}: {cls.__name__} must be constructible as (params, model, control_period_s)"
        ) from None
    except ValueError:
        pass  # no signature to read (a C extension type): leave it to the first call
    return cls


def probe(name: str, params: ControllerParams, model_path: Path, control_period_s: float) -> None:
    """Construct the controller `name` with its validated `params` for the vehicle at
    `model_path`, reset it and call it once at hover: TypeError, naming the controller, when
    that fails or the call does not return four numbers. Built-ins are not probed; a probe is
    made once per controller and parameters in a process."""
    if name in CONTROLLERS:
        return
    cls = resolve(name)
    key = (name, repr(params), str(model_path), control_period_s)
    if key in _PROBED:
        return
    from btsmc.dynamics import ModelCoefficients
    from btsmc.state import Reference, State
    from btsmc.vehicle import load_vehicle

    vehicle = load_vehicle(model_path)
    model = ModelCoefficients.from_vehicle(vehicle, params.yaw_convention)
    hover = vehicle.hover_speed_rad_s
    zero3, zero4 = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)
    state = State(0.0, *([0.0] * 8), zero3, zero3, (0.0, 0.0, 0.0, 1.0), zero3, (hover,) * 4)
    where = f"{name!r} ({cls.__module__}.{cls.__qualname__})"
    try:
        controller = cls(params, model, control_period_s)
        controller.reset()
        out = controller(0.0, state, Reference(zero4, zero4, zero4))
    except Exception as exc:  # the user's code failed on the contract's first call
        raise TypeError(one_line(f"{where} fails at hover: {_why(exc)}")) from None
    try:
        values = [float(v) for v in out]
    except (TypeError, ValueError):
        values = []
    if len(values) != 4:
        raise TypeError(one_line(f"{where} must return (u1, u2, u3, u4), not {out!r}"))
    names = getattr(controller, "diagnostic_names", ())
    if len(names) != len(getattr(controller, "diagnostics", ())):
        raise TypeError(f"{where}: diagnostics and diagnostic_names differ in length")
    _PROBED.add(key)


def _from_path(name: str) -> type[Controller]:
    module_name, _, attr = name.partition(":")
    if not module_name or not attr:
        raise ImportError(f"{name!r} is not of the form package.module:ClassName")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # a module's own failure is the user's input: one line, exit 2
        raise ImportError(
            one_line(f"cannot import {module_name!r} for {name!r}: {_why(exc)}")
        ) from None
    obj: object = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise ImportError(f"module {module_name!r} has no {attr!r} (for {name!r})") from None
    return check_contract(obj, name)


def _from_entry_point(point: metadata.EntryPoint) -> type[Controller]:
    try:
        obj = point.load()
    except Exception as exc:
        raise ImportError(
            one_line(
                f"entry point {point.name!r} ({point.value}, group {ENTRY_POINT_GROUP}) does not "
                f"load: {_why(exc)}"
            )
        ) from None
    return check_contract(obj, point.name)


def _entry_points() -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def _why(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__
