"""The `btsmc` program: parse the command line, dispatch, map outcomes to exit statuses.

Exit statuses (README "Commands"): 0 success; 1 an internal error (a bug); 2 bad input; 3 a run
failed (its log written and closed); 130 SIGINT; 143 SIGTERM.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys

from btsmc import __version__
from btsmc.cli import signals  # light: installed before the heavy imports of the commands

COMMANDS = (
    "run",
    "validate",
    "paper",
    "compare",
    "report",
    "recover",
    "sweep",
    "bench",
    "tune",
    "schema",
)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The command line's parser, with every command; `only`: with that command alone (the
    parser of a command line that names it first: the other commands' modules stay unimported,
    docs/engines.md#start-up)."""
    parser = argparse.ArgumentParser(
        prog="btsmc",
        description="Quadrotor flight-control testbed: BTSMC, SMC and PID on MuJoCo and the "
        "paper's analytic model.",
    )
    parser.add_argument("--version", action="version", version=f"btsmc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS if only is None else (only,):
        try:
            module = importlib.import_module(f"btsmc.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"btsmc.cli.{name}":
                raise
            continue
        module.add_parser(sub)
    return parser


def command_of(argv: list[str]) -> str | None:
    """The command a command line names first, or None (no command, or an option first)."""
    return argv[0] if argv and argv[0] in COMMANDS else None


def main(argv: list[str] | None = None) -> int:
    """Run the command line `argv`; return the exit status. A signal before or between runs
    ends the program with 130 (SIGINT) or 143 (SIGTERM) and one line, never a traceback."""
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("btsmc: interrupted by SIGINT (exit 130)", file=sys.stderr, flush=True)
        return signals.exit_code_for(signal.SIGINT)
    except signals.Terminated:
        print("btsmc: terminated by SIGTERM (exit 143)", file=sys.stderr, flush=True)
        return signals.exit_code_for(signal.SIGTERM)


def _main(argv: list[str] | None) -> int:
    from btsmc.cli import common
    from btsmc.errors import InputError, RunError

    parser = build_parser(command_of(sys.argv[1:] if argv is None else argv))
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except common.BadInput as exc:
        for line in exc.lines:
            common.error(line)
        return common.EXIT_BAD_INPUT
    except InputError as exc:
        common.error(str(exc))
        return common.EXIT_BAD_INPUT
    except RunError as exc:
        common.error(str(exc))
        return common.EXIT_RUN_FAILED
    except BrokenPipeError:
        return common.EXIT_OK
    except Exception as exc:  # a bug: one line, the traceback only on request
        if os.environ.get("BTSMC_DEBUG"):
            raise
        common.error(common.internal_error_line(exc))
        return common.EXIT_INTERNAL


HEADLESS_GL = ("MUJOCO_GL", "disable")
"""every command is headless: unless the user names an OpenGL backend, MuJoCo and dm_control
load none (mujoco's import of glfw alone runs a Python subprocess to read glfw's version)"""


def entry() -> None:
    from btsmc.cli.exit import leave

    os.environ.setdefault(*HEADLESS_GL)
    signals.install_process_defaults()
    leave(main(), command_of(sys.argv[1:]))


if __name__ == "__main__":
    entry()
