"""SIGINT and SIGTERM: stop the current run cleanly, keep every completed run, exit 130 or 143.

NOTE for every command that runs scenarios (`paper`, `compare`, `sweep`, ...): use this module,
so that a signal means the same thing everywhere. The pattern (as in btsmc/cli/run.py):

    from btsmc.cli import signals

    with signals.handled() as stop:
        for scenario in scenarios:
            if stop.requested():
                break                      # do not start another run
            result = simulate(scenario, ..., should_stop=stop)
            ...print its JSON line / table row now, so a completed run is already reported...
            if result.status == "interrupted":
                break
    if stop.requested():
        signals.report(stop)               # one line on stderr
        return stop.exit_code              # 130 for SIGINT, 143 for SIGTERM

`stop` is callable (`stop()` is `stop.requested()`), so it can be handed to `btsmc.simulate`
as `should_stop`; the loop checks it every CHUNK_STEPS physics steps, ends the
run with status 'interrupted' and closes its recorders (the MCAP log stays valid), and the log's
summary carries `stop.exit_code`. A second signal of the same kind while stopping acts as the
default would (SIGINT raises KeyboardInterrupt, SIGTERM raises `Terminated`), for a user who
will not wait; the loop's `finally` still closes the recorders.

Outside `handled()`, `install_process_defaults()` (called first thing by btsmc/cli/main.py) turns
SIGTERM into the `Terminated` exception, so that even during start-up the program exits 143 with
one line and no traceback, as it exits 130 on KeyboardInterrupt.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

HANDLED = (signal.SIGINT, signal.SIGTERM)


class Terminated(BaseException):
    """SIGTERM outside a handled section (a BaseException, like KeyboardInterrupt)."""

    exit_code = 143

    def __str__(self) -> str:
        return "SIGTERM"


def exit_code_for(signum: int) -> int:
    """The shell's convention: 128 + the signal number (SIGINT 130, SIGTERM 143)."""
    return 128 + int(signum)


class StopRequest:
    """Set by the first SIGINT or SIGTERM inside `handled()`; read by the loop."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def requested(self) -> bool:
        """True once a signal has arrived."""
        return self.signum is not None

    __call__ = requested

    @property
    def exit_code(self) -> int:
        """130 after SIGINT, 143 after SIGTERM; 0 if no signal came."""
        return exit_code_for(self.signum) if self.signum is not None else 0

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name if self.signum is not None else ""

    @property
    def reason(self) -> str:
        """The message a stopped run carries (in its JSON line and in its log's summary)."""
        return f"stopped by {self.signal_name}" if self.signum is not None else ""


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated(signum)


def install_process_defaults() -> None:
    """SIGTERM raises `Terminated` (exit 143, no traceback) wherever the program is."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _raise_terminated)


@contextmanager
def handled(signals: tuple[int, ...] = HANDLED) -> Iterator[StopRequest]:
    """Within the block, SIGINT and SIGTERM set the yielded `StopRequest` instead of killing.

    Only the main thread can install handlers; elsewhere the block runs with a request that
    is never set (the default behaviour stays)."""
    stop = StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    previous: dict[int, Any] = {}

    def on_signal(signum: int, frame: FrameType | None) -> None:
        if stop.signum is None:
            stop.signum = signum
            return
        # a second signal: the user will not wait
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated(signum)

    for s in signals:
        previous[s] = signal.signal(s, on_signal)
    try:
        yield stop
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def report(stop: StopRequest, detail: str = "") -> None:
    """The one line on stderr that says the command stopped on a signal."""
    from btsmc.cli.common import error

    tail = f": {detail}" if detail else ""
    error(f"btsmc: {stop.reason} (exit {stop.exit_code}){tail}")
