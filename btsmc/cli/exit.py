"""The program's exit without the interpreter's teardown (docs/engines.md#start-up).

A `btsmc run` process ends holding numba's compiled kernels, LLVM's JIT, MuJoCo and some
thousand modules; the interpreter's own teardown (freeing every module and object one by one)
took longer than loading the warm kernels did. `leave` ends a command that ran in this process
alone the way the interpreter would, less that teardown: the exit handlers run (`atexit`, and
through it `weakref.finalize`), stdout and stderr are flushed, and the process exits with the
command's status. A command whose work may outlive it in other threads or processes (sweep,
bench, tune: Dask, pools, Optuna's storage), or a process with a live non-daemon thread, exits
the interpreter's ordinary way.
"""

from __future__ import annotations

import atexit
import os
import sys
import threading

QUICK_EXIT = frozenset({"run", "validate", "paper", "compare", "report", "recover", "schema"})
"""the commands that do all their work in this process, synchronously"""


def _threads_done() -> bool:
    main = threading.main_thread()
    return not any(t is not main and not t.daemon and t.is_alive() for t in threading.enumerate())


def leave(status: int, command: str | None) -> None:
    """Exit with `status` (never returns); `command`: the command that ran (None: none)."""
    if command in QUICK_EXIT and _threads_done():
        atexit._run_exitfuncs()
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        except (OSError, ValueError):  # a closed pipe: the interpreter's own exit reports it
            sys.exit(status)
        os._exit(status)
    sys.exit(status)


__all__ = ["QUICK_EXIT", "leave"]
