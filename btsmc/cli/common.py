"""What the commands share: exit statuses, error lines, JSON lines, progress bars, tables."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from btsmc import CHANNELS
from btsmc.errors import InputError

if TYPE_CHECKING:
    from btsmc.scenario import Scenario

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_RUN_FAILED = 3
EXIT_SIGINT = 130

_SEVERITY = (EXIT_OK, EXIT_RUN_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL)
"""the statuses of a multi-file command from the mildest to the worst: a bug in btsmc (1)
outranks bad input (2), which outranks a run that failed or was lost (3)"""


def worst(a: int, b: int) -> int:
    """The worse of two exit statuses (`_SEVERITY`; a status outside it, a signal's, wins)."""

    def rank(code: int) -> int:
        return _SEVERITY.index(code) if code in _SEVERITY else len(_SEVERITY)

    return a if rank(a) >= rank(b) else b


def internal_error_line(exc: BaseException) -> str:
    """The one line of a bug in btsmc (exit 1)."""
    return (
        f"btsmc: internal error: {type(exc).__name__}: {exc} (set BTSMC_DEBUG=1 for the traceback)"
    )


class BadInput(InputError):
    """Bad input found by a command, one line per problem: the lines go to stderr and the exit
    status is 2."""

    def __init__(self, lines: list[str]) -> None:
        ValueError.__init__(self, "\n".join(lines))
        self.file, self.line, self.field, self.message = "", None, "", "\n".join(lines)
        self.lines = lines


def error(line: str) -> None:
    """One line on stderr."""
    print(line, file=sys.stderr, flush=True)


def json_safe(value: Any) -> Any:
    """`value` with every non-finite float (NaN, +-inf: a lost run's errors) as None, which JSON
    writes as null; mappings, lists and tuples are walked."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def emit_json(obj: dict[str, Any]) -> None:
    """One JSON object on one line of stdout; a non-finite number goes out as null."""
    text = json.dumps(json_safe(obj), separators=(",", ":"), allow_nan=False, default=str)
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


def load_all(files: Iterable[str]) -> list[Scenario]:
    """Load every file first, so that one bad file stops the command before any physics runs."""
    from btsmc.scenario import ScenarioError, load_scenario

    scenarios, problems = [], []
    for f in files:
        try:
            scenarios.append(load_scenario(Path(f)))
        except ScenarioError as exc:
            problems.append(str(exc))
    if problems:
        raise BadInput(problems)
    return scenarios


def check_log_dir(log_dir: Path | None) -> None:
    """--log-dir must be a writable directory, or creatable in one: else bad input."""
    from btsmc.scenario import log_dir_problem

    problem = log_dir_problem(log_dir) if log_dir is not None else None
    if problem:
        raise BadInput([f"{log_dir}: --log-dir: {problem}"])


def show_progress(json_mode: bool) -> bool:
    """A progress bar only for a person at a terminal: not under --json, not into a pipe."""
    return not json_mode and sys.stderr.isatty()


def count_bar(total: int, label: str, unit: str, json_mode: bool, initial: int = 0) -> Any:
    """A tqdm bar on stderr counting whole items (`unit`: case, draw, trial) for a person at a
    terminal (show_progress), or None; the caller updates and closes it."""
    if not show_progress(json_mode):
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=label, unit=unit, file=sys.stderr)


def notice_printer(bar: Any, prefix: str = "") -> Callable[[str], None]:
    """A one-line notice on stderr (`prefix` before it) that does not tear `bar`: written
    through the bar when there is one, else as an error line."""

    def notice(line: str) -> None:
        if bar is not None:
            bar.write(f"{prefix}{line}", file=sys.stderr)
        else:
            error(f"{prefix}{line}")

    return notice


@contextmanager
def progress_bar(total: int, label: str, enabled: bool) -> Iterator[Callable[[int], None] | None]:
    """A tqdm bar on stderr counting physics steps; yields an update(done) callback or None."""
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    bar = tqdm(total=total, desc=label, unit="step", unit_scale=True, leave=False, file=sys.stderr)
    last = [0]

    def update(done: int) -> None:
        bar.update(done - last[0])
        last[0] = done

    try:
        yield update
    finally:
        bar.close()


def file_size(path: str | Path) -> str:
    """A file's size as a person reads it: '812 kB', '23.4 MB' (SI units); '?' when gone."""
    try:
        size = float(Path(path).stat().st_size)
    except OSError:
        return "?"
    for unit in ("B", "kB", "MB"):
        if size < 1000.0:
            return f"{size:.0f} {unit}" if unit != "MB" else f"{size:.1f} {unit}"
        size /= 1000.0
    return f"{size:.2f} GB"


def metrics_table(
    metrics: dict[str, dict[str, float]],
    names: Iterable[str] | None = None,
    yaw_convention: str | None = "torque",
) -> str:
    """A per-channel table of the metrics, one row per channel, with units: a `unit` column (the
    channel's, for the tracking errors) or an `input` column (the channel's input and its unit,
    for effort and chattering), and each metric's unit in its head (btsmc/units.py).
    `yaw_convention` gives u4's unit (None: not known)."""
    from btsmc import units

    names = list(names or metrics.keys())
    heads = [units.metric_header(n) for n in names]
    widths = [max(18, len(h) + 2) for h in heads]
    by_input = any(n in units.INPUT_METRIC_UNITS for n in names)
    by_channel = any(n in units.ERROR_METRICS for n in names)
    cells: dict[str, list[str]] = {c: [] for c in CHANNELS}
    head = f"{'channel':<8}"
    if by_channel:
        head += f"{'unit':<6}"
        for c in CHANNELS:
            cells[c].append(f"{units.CHANNEL_UNITS[c]:<6}")
    if by_input:
        labels = {c: units.input_label(c, yaw_convention) for c in CHANNELS}
        width = max(len(v) for v in labels.values()) + 2
        head += f"{'input':<{width}}"
        for c in CHANNELS:
            cells[c].append(f"{labels[c]:<{width}}")
    head += "".join(f"{h:>{w}}" for h, w in zip(heads, widths, strict=True))
    rows = [head]
    for c in CHANNELS:
        values = "".join(f"{metrics[n][c]:>{w}.6g}" for n, w in zip(names, widths, strict=True))
        rows.append(f"{c:<8}" + "".join(cells[c]) + values)
    return "\n".join(rows)


def controller_type(name: str) -> str:
    """An argparse type: `name` if it resolves to a controller (docs/controllers.md)."""
    import argparse

    from btsmc.controllers import resolve_controller

    try:
        resolve_controller(name)
    except (KeyError, ImportError, TypeError) as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return name


def add_run_options(parser: Any, plant: bool = True) -> None:
    """--plant, --actuation, --controller, --log-dir, --no-log and --json."""
    from btsmc.controllers import CONTROLLERS
    from btsmc.plants import PLANTS

    if plant:
        parser.add_argument("--plant", choices=PLANTS.names(), help="override the file's plant")
    parser.add_argument(
        "--actuation", choices=("rotors", "ideal"), help="override the file's actuation"
    )
    parser.add_argument(
        "--controller",
        type=controller_type,
        metavar="TYPE",
        help="override the file's controller: "
        f"{', '.join(CONTROLLERS.names())}, an entry point or package.module:ClassName",
    )
    parser.add_argument(
        "--log-dir",
        type=Path,
        help="where MCAP logs go (default: the scenario's log.dir, else logs/)",
    )
    parser.add_argument("--no-log", action="store_true", help="write no MCAP log")
    parser.add_argument(
        "--json", action="store_true", help="one JSON object per run per line on stdout"
    )
    add_engine_option(parser)


def add_engine_option(parser: Any) -> None:
    """--engine auto|loop|compiled (btsmc/single/, docs/engines.md)."""
    from btsmc.single.support import ENGINES

    parser.add_argument(
        "--engine",
        choices=ENGINES,
        default="auto",
        help="what flies a run: the compiled engine, the per-step loop, or auto (compiled when "
        "the scenario uses only what it implements; the default)",
    )
