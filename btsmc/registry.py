"""Controllers and plants registered by name, in one place.

Modelled on dm_control's suite (`containers.TaggedTasks`): each built-in controller class and
plant factory is added under its name by a call to `Registry.add(name)` (which returns a
decorator, applied at once), and everything that needs the names (the CLI's choices, scenario
validation, `btsmc paper`, the tests) reads them from here:

    CONTROLLERS.add("pid")(PIDController)          # btsmc/controllers/__init__.py
    PLANTS.add("analytic")(analytic_plant)         # btsmc/plants/__init__.py (as a decorator)

A controller from outside btsmc is not registered: it is named by an entry point or
`package.module:ClassName` (btsmc/controllers/discovery.py, docs/controllers.md).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import TypeVar

from btsmc.errors import BtsmcError

T = TypeVar("T")


class UnknownName(BtsmcError, KeyError):
    """A name that is not registered; `str()` lists the registered ones."""

    def __init__(self, kind: str, name: str, choices: tuple[str, ...]) -> None:
        self.kind = kind
        self.name = name
        self.choices = choices
        super().__init__(f"unknown {kind} {name!r} (expected one of: {', '.join(choices)})")

    def __str__(self) -> str:
        return str(self.args[0])


class Registry(Mapping[str, T]):
    """Entries of one kind by name, in registration order (a read-only mapping)."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._entries: dict[str, T] = {}

    def add(self, name: str) -> Callable[[T], T]:
        """A decorator registering its argument under `name` (a name is registered once)."""

        def register(entry: T) -> T:
            if name in self._entries and self._entries[name] is not entry:
                raise ValueError(f"{self.kind} {name!r} is registered already")
            self._entries[name] = entry
            return entry

        return register

    def get(self, name: str) -> T:
        """The entry named `name`; UnknownName (a KeyError) lists the choices."""
        try:
            return self._entries[name]
        except KeyError:
            raise UnknownName(self.kind, name, self.names()) from None

    def __getitem__(self, name: str) -> T:
        return self.get(name)

    def names(self) -> tuple[str, ...]:
        return tuple(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)


CONTROLLERS: Registry[type] = Registry("controller")
"""controller classes (subclasses of btsmc.controllers.base.Controller) by scenario name"""

PLANTS: Registry[Callable[..., object]] = Registry("plant")
"""plant factories `(model, model_path, timestep_s, actuation, **options) -> Plant` by name"""
