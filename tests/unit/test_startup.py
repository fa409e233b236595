"""A process's start-up (docs/engines.md#start-up): one kernel per law, numba's target readied
without scipy.linalg, one command's parser, the quick exit."""

from __future__ import annotations

import os
import subprocess
import sys

from numba import types

from btsmc.batch.flown_law import (
    CTRL_BTSMC,
    CTRL_PID,
    CTRL_SMC,
    STEPS,
    _flown,
    btsmc_u,
    controller_u,
    controller_unwind,
    pid_unwound,
)
from btsmc.batch.pack import CONTROLLER_CODES
from btsmc.cli.exit import QUICK_EXIT
from btsmc.cli.main import COMMANDS, build_parser, command_of
from btsmc.single.kernels import kernel_for


def test_a_constant_controller_code_compiles_its_law_alone() -> None:
    assert CONTROLLER_CODES == {"pid": CTRL_PID, "smc": CTRL_SMC, "btsmc": CTRL_BTSMC}
    assert _flown(types.literal(CTRL_BTSMC), 0, controller_u) is btsmc_u
    assert _flown(types.literal(CTRL_PID), 1, controller_unwind) is pid_unwound
    for code, (u, unwind) in STEPS.items():
        assert _flown(types.literal(code), 0, controller_u) is u
        assert _flown(types.literal(code), 1, controller_unwind) is unwind
    # a code known only at run time (the batch kernels: law.ctype) compiles all three
    assert _flown(types.int64, 0, controller_u) is controller_u
    assert _flown(types.int64, 1, controller_unwind) is controller_unwind


def test_each_plant_and_law_has_its_own_kernel() -> None:
    kernels = {(plant, c): kernel_for(plant, c) for plant in ("mujoco", "analytic") for c in STEPS}
    assert len({id(k) for k in kernels.values()}) == 6
    for (_, code), kernel in kernels.items():
        (cell,) = kernel.py_func.__closure__  # the controller code, its one constant
        assert cell.cell_contents == code


def test_a_command_line_builds_its_own_command_alone() -> None:
    def commands(parser):  # type: ignore[no-untyped-def]
        (sub,) = [a for a in parser._actions if a.dest == "command"]
        return set(sub.choices)

    assert commands(build_parser()) == set(COMMANDS)
    assert commands(build_parser(command_of(["run", "x.yaml", "--no-log"]))) == {"run"}
    assert command_of(["--version"]) is None and command_of([]) is None
    assert command_of(["sweep", "s.yaml"]) == "sweep"
    assert {"sweep", "bench", "tune"}.isdisjoint(QUICK_EXIT) and "run" in QUICK_EXIT
    assert set(COMMANDS) >= QUICK_EXIT


def test_numba_is_readied_without_importing_scipy_linalg() -> None:
    code = (
        "import sys\n"
        "from btsmc.batch.numba_target import BLAS_PROBE, ready_target\n"
        "ready_target()\n"
        "import numba.np.arraymath\n"
        "print('scipy.linalg' in sys.modules, BLAS_PROBE in sys.modules)\n"
        "import scipy.linalg.cython_blas\n"  # and the import system is as it was
        "print('scipy.linalg' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False", "True"]


def test_the_quick_exit_keeps_the_status_and_the_output() -> None:
    code = (
        "import atexit, sys\n"
        "from btsmc.cli.exit import leave\n"
        "atexit.register(lambda: print('exit handler ran'))\n"
        "sys.stdout.write('buffered')\n"
        "leave(3, 'run')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 3
    assert out.stdout == "bufferedexit handler ran\n"


def test_a_command_loads_no_opengl_unless_asked(tmp_path) -> None:  # type: ignore[no-untyped-def]
    code = (
        "import atexit, os, sys\n"
        "from btsmc.cli.main import entry\n"
        "atexit.register(lambda: print(os.environ['MUJOCO_GL']))\n"
        f"sys.argv = ['btsmc', 'schema', '--output', {str(tmp_path / 's.json')!r}]\n"
        "entry()\n"
    )
    for given, seen in ((None, "disable"), ("egl", "egl")):
        env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
        if given is not None:
            env["MUJOCO_GL"] = given
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        assert out.returncode == 0, out.stderr
        assert out.stdout.split()[-1] == seen
