"""Set-up of each worker process of the sweep's local Dask cluster (a Dask worker preload).

A Ctrl-C reaches the whole process group, the cluster's worker processes included. The sweep
(the parent) decides what it means: the running cases finish, no further one starts. So the
workers ignore SIGINT, as the pool's workers do, instead of each printing a traceback.
"""

from __future__ import annotations

import signal
import threading
from typing import Any


def dask_setup(worker: Any) -> None:
    """Called by Dask in each worker process as it starts."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
