"""The files the package comes with: the bundled scenarios, the MJCF model, the Foxglove layouts.

In a checkout (and an editable install, `pip install -e .`) they are the repository's own
`scenarios/`, `models/` and `foxglove/`. A regular install (`pip install .`, a wheel) carries
copies of them inside the package, as `btsmc/_data/scenarios`, `btsmc/_data/models` and
`btsmc/_data/foxglove` (setup.py copies them in when the wheel is built). `data_root()` is the
first of the two that holds the bundled model and scenarios, so `btsmc.bundled(name)` gives the
same file from any working directory:

    import btsmc
    scenario = btsmc.load_scenario(btsmc.bundled("paper_step.yaml"))
"""

from __future__ import annotations

from pathlib import Path

CHECKOUT = Path(__file__).resolve().parent.parent
"""the repository, when the package runs from one"""
PACKAGED = Path(__file__).resolve().parent / "_data"
"""the copies a regular install carries"""
_PROBES = (Path("scenarios") / "paper_step.yaml", Path("models") / "quadrotor.xml")


def data_root() -> Path:
    """The directory holding `scenarios/`, `models/` and `foxglove/`: the checkout's when the
    package runs from one, else the installed package's copies."""
    for root in (CHECKOUT, PACKAGED):
        if all((root / p).is_file() for p in _PROBES):
            return root
    return CHECKOUT


def bundled(name: str) -> Path:
    """The absolute path of a bundled scenario or sweep file, e.g. `bundled("paper_step.yaml")`
    or `bundled("sweeps/paper_step_mass.yaml")`; FileNotFoundError names the ones there are."""
    directory = data_root() / "scenarios"
    path = directory / name
    if not path.is_file():
        there = sorted(str(p.relative_to(directory)) for p in directory.glob("**/*.yaml"))
        raise FileNotFoundError(
            f"no bundled scenario {name!r} in {directory} (there are: {', '.join(there)})"
        )
    return path
