"""The local process pool: one process per worker, one case at a time each, over a pipe.

Unlike `concurrent.futures.ProcessPoolExecutor` (whose pool breaks as a whole, losing every
queued case, when one worker dies), each worker here is its own process with its own pipe, so
the pool knows which case a dead worker was running. A worker killed mid-case (the kernel's
out-of-memory killer, a `kill -9`) is replaced and its case runs again on a fresh worker; a
case whose worker dies `MAX_ATTEMPTS` times becomes an `error` row. The other workers go on.

Workers are started with `spawn` (a fresh interpreter: no threads or MuJoCo state inherited),
ignore SIGINT (a Ctrl-C reaches the whole process group; the parent decides), and exit quietly
when their parent goes away (a `kill -9` of the sweep leaves no orphan running cases).
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import threading
import time
import warnings
from collections import deque
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection, wait
from typing import Any

from btsmc.sweep.cases import CaseTask
from btsmc.sweep.worker import error_row, run_case

MAX_ATTEMPTS = 3
"""a case whose worker process dies this many times becomes an `error` row"""
PARENT_CHECK_S = 1.0
"""how often a worker checks that the sweep that started it is still there [s]"""


def _watch_parent(parent_pid: int) -> None:
    while True:
        time.sleep(PARENT_CHECK_S)
        if os.getppid() != parent_pid:
            os._exit(0)


def serve(conn: Connection, run: Callable[[CaseTask], dict[str, Any]]) -> None:
    """A worker's life: receive a case, send its row back, until told to stop (None) or the
    parent is gone. Never prints a traceback: a case that raises is an error row already."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()
    try:
        while True:
            task = conn.recv()
            if task is None:
                return
            row = run(task)
            try:
                conn.send(row)
            except (EOFError, OSError):
                raise
            except Exception as exc:  # a row that does not pickle: a bug, reported in its row
                why = f"the row did not pickle: {type(exc).__name__}: {exc}".splitlines()[0]
                conn.send(error_row(task, why))
    except (EOFError, OSError):
        return  # the parent closed the pipe or went away


def how_it_ended(exitcode: int | None) -> str:
    """A dead worker's exit status in words: 'killed by SIGKILL', 'exit status 1'."""
    if exitcode is None:
        return "ended"
    if exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit status {exitcode}"


class _Worker:
    """One worker process, its end of the pipe and the case it is running."""

    def __init__(self, ctx: Any, run: Callable[[CaseTask], dict[str, Any]]) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=serve, args=(child, run), daemon=True)
        self.process.start()
        child.close()
        self.task: CaseTask | None = None

    def give(self, task: CaseTask) -> None:
        self.task = task
        with contextlib.suppress(OSError):  # died just now: its sentinel tells, the case re-runs
            self.conn.send(task)

    def stop(self) -> None:
        with contextlib.suppress(OSError):
            self.conn.send(None)

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(timeout=5)
        self.conn.close()


def run_pool(
    tasks: Sequence[CaseTask],
    jobs: int,
    on_result: Callable[[dict[str, Any]], None],
    should_stop: Callable[[], bool],
    notice: Callable[[str], None],
    run: Callable[[CaseTask], dict[str, Any]] = run_case,
) -> dict[int, int]:
    """Run `tasks` on `jobs` worker processes, calling `on_result(row)` as each case finishes.

    `run` is what a worker calls on each case (a module-level function: workers import it).
    Once `should_stop()` is true no further case starts; the running ones finish. Returns the
    cases that were run again after their worker died: case id -> worker deaths."""
    ctx = mp.get_context("spawn")
    with warnings.catch_warnings():
        # a killed resource tracker is relaunched with a warning: the pool registers nothing
        # with it (pipes, no named semaphores), so nothing can leak
        warnings.filterwarnings("ignore", "resource_tracker: process died", UserWarning)
        return _run(ctx, tasks, jobs, on_result, should_stop, notice, run)


def _run(
    ctx: Any,
    tasks: Sequence[CaseTask],
    jobs: int,
    on_result: Callable[[dict[str, Any]], None],
    should_stop: Callable[[], bool],
    notice: Callable[[str], None],
    run: Callable[[CaseTask], dict[str, Any]],
) -> dict[int, int]:
    queue = deque(tasks)
    slots: list[_Worker | None] = [None] * min(jobs, len(tasks))
    deaths: dict[int, int] = {}
    clean = False
    try:
        while True:
            if queue and not should_stop():
                for i, w in enumerate(slots):
                    if not queue:
                        break
                    if w is not None and w.task is None and not w.process.is_alive():
                        w.kill()  # died between cases: nothing lost
                        w = slots[i] = None
                    if w is None:
                        w = slots[i] = _Worker(ctx, run)
                    if w.task is None:
                        w.give(queue.popleft())
            busy = [w for w in slots if w is not None and w.task is not None]
            if not busy:
                break
            ready = set(wait([c for w in busy for c in (w.conn, w.process.sentinel)]))
            for w in busy:
                if w.conn not in ready and w.process.sentinel not in ready:
                    continue
                task, row = w.task, _receive(w)
                assert task is not None
                w.task = None
                if row is not None:
                    on_result(row)
                    continue
                # the worker died running `task`: replace it, run the case again
                w.kill()
                slots[slots.index(w)] = None
                n = deaths[task.case] = deaths.get(task.case, 0) + 1
                how = how_it_ended(w.process.exitcode)
                if n >= MAX_ATTEMPTS:
                    notice(f"case {task.case}: its worker process died {n} times ({how}): error")
                    on_result(error_row(task, f"worker process died {n} times ({how})"))
                else:
                    notice(
                        f"case {task.case}: its worker process died ({how}); "
                        f"running it again (attempt {n + 1} of {MAX_ATTEMPTS})"
                    )
                    queue.appendleft(task)
        clean = True
    finally:
        workers = [w for w in slots if w is not None]
        for w in workers:
            if clean:
                w.stop()
        for w in workers:
            if clean:
                w.process.join(timeout=5)
            w.kill()
    return deaths


def _receive(w: _Worker) -> dict[str, Any] | None:
    """The row a worker sent, or None if it died before sending it whole."""
    try:
        if w.conn.poll():
            return w.conn.recv()
    except (EOFError, OSError):
        return None
    except Exception:  # a row cut short by the worker's death does not unpickle
        return None
    return None
