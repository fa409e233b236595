"""`btsmc.bundled(name)`: the bundled scenarios from any directory, in a checkout (an editable
install) and in a regular install's layout (the package with its btsmc/_data/ copies, as
setup.py's build_py writes them into a wheel)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import ROOT

PROBE = """\
import btsmc
from btsmc.scenario import load_scenario
from btsmc.vehicle import DEFAULT_MODEL
path = btsmc.bundled("paper_step.yaml")
print(btsmc.__file__)
print(path)
print(DEFAULT_MODEL)
sweep = btsmc.bundled("sweeps/paper_step_mass.yaml")
print(load_scenario(path).name, load_scenario(btsmc.bundled("pid_step.yaml")).name, sweep.is_file())
"""


def probe(cwd: Path, pythonpath: str) -> list[str]:
    done = subprocess.run(
        [sys.executable, "-c", PROBE],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env={"PYTHONPATH": pythonpath, "PATH": "/usr/bin:/bin"},
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def test_bundled_scenarios_from_another_directory_in_the_checkout(tmp_path: Path) -> None:
    module, path, model, names = probe(tmp_path, str(ROOT))
    assert Path(module).parent == ROOT / "btsmc"
    assert Path(path) == ROOT / "scenarios" / "paper_step.yaml"
    assert Path(model) == ROOT / "models" / "quadrotor.xml"
    assert names == "paper-step pid-step True"


@pytest.mark.slow
def test_a_regular_install_carries_the_scenarios_and_the_model(tmp_path: Path) -> None:
    lib = tmp_path / "lib"
    build = subprocess.run(
        [sys.executable, "setup.py", "-q", "build_py", "--build-lib", str(lib)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert build.returncode == 0, build.stderr
    work = tmp_path / "elsewhere"
    work.mkdir()
    module, path, model, names = probe(work, str(lib))
    data = lib / "btsmc" / "_data"
    assert Path(module).parent == lib / "btsmc"  # the installed copy, not the checkout
    assert Path(path) == data / "scenarios" / "paper_step.yaml"
    assert Path(model) == data / "models" / "quadrotor.xml"
    assert names == "paper-step pid-step True"
    assert (data / "foxglove" / "layout.json").is_file()
