"""`btsmc report LOG.mcap...`: the metrics table and the figures of each run, from logs alone."""

from __future__ import annotations

import argparse
from pathlib import Path

from btsmc import units
from btsmc.cli import common

TABLE = ("rmse", "max_abs_error", "final_abs_error")
"""the columns `btsmc run` prints, in its order"""


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="metrics and figures from MCAP logs", description=__doc__)
    p.add_argument("files", nargs="+", metavar="LOG", help="MCAP logs written by btsmc")
    p.add_argument("--out", type=Path, help="directory for the figures (default: beside each log)")
    p.add_argument("--no-figures", action="store_true", help="print the metrics only")
    p.add_argument("--json", action="store_true", help="one JSON object per run per line")
    p.set_defaults(handler=main)


def _check(path: Path) -> str | None:
    """One line saying why `path` is no log the report can read, or None."""
    if not path.is_file():
        return f"{path}: LOG: no such file"
    if path.name.endswith(".partial"):
        return f"{path}: LOG: an unfinished log; rebuild it first with `btsmc recover {path}`"
    with open(path, "rb") as f:
        if f.read(8) != b"\x89MCAP0\r\n":
            return f"{path}: LOG: not an MCAP file (no MCAP magic at its start)"
    from btsmc.recorders.mcap.reader import LogError, run_prefixes

    try:
        if not run_prefixes(path):
            return f"{path}: LOG: no btsmc.run metadata record (not a log btsmc wrote)"
    except (LogError, Exception) as exc:  # the mcap reader's own errors
        return f"{path}: LOG: cannot read it as MCAP ({type(exc).__name__}: {exc})"
    return None


def describe(report) -> str:  # type: ignore[no-untyped-def]
    """The run's table (as `btsmc run` prints it), then the other metrics and the figures."""
    prefix = f" prefix={report.prefix}" if report.prefix else ""
    lines = [
        f"{report.scenario}: plant={report.plant} actuation={report.actuation} "
        f"controller={report.controller} status={report.status} samples={report.samples}"
        f"{prefix}",
        common.metrics_table(report.metrics, TABLE),
    ]
    m = report.metrics
    extra = [n for n in ("control_effort", "chattering") if n in m]
    if extra:
        lines.append(common.metrics_table(m, extra, report.yaw_convention))
    for name in ("overshoot", "settling_time"):
        if m.get(name):
            values = ", ".join(
                f"{c} {v:.6g}" if v is not None else f"{c} not settled" for c, v in m[name].items()
            )
            lines.append(f"{units.metric_header(name)}: {values}")
    if "saturation_share" in m:
        share = m["saturation_share"].get("any_rotor", 0.0)
        lines.append(f"{units.metric_header('saturation_share')} of samples: {share:.6g}")
    match = report.matches_run
    if match is None:
        said = "unknown (no summary record)"
    elif match:
        said = "yes"
    elif not report.every_control_step:  # expected: the run's are of every control step
        said = "no, as expected of a log thinned by log.rate (the run's are of every step)"
    else:
        said = "NO"
    lines.append(f"equal to the run's own metrics: {said}")
    if report.note:
        lines.append(f"note: {report.note}")
    lines.append(f"log: {report.log}")
    if report.figures:
        lines.append("figures: " + ", ".join(report.figures))
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    from btsmc.recorders.mcap.reader import run_prefixes
    from btsmc.report import report_log

    paths = [Path(f) for f in args.files]
    problems = [line for line in (_check(p) for p in paths) if line]
    if problems:
        raise common.BadInput(problems)
    for path in paths:
        for prefix in run_prefixes(path):  # one pass over the log per run, in bounded memory
            report = report_log(path, prefix, args.out, figures=not args.no_figures)
            if args.json:
                common.emit_json(report.as_json())
            else:
                print(describe(report), flush=True)
                print(flush=True)
    return common.EXIT_OK
