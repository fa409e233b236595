"""`btsmc recover FILE.partial...`: rebuild an indexed MCAP from the log a killed run left."""

from __future__ import annotations

import argparse
from pathlib import Path

from btsmc.cli import common


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "recover",
        help="rebuild an indexed .mcap from a killed run's .mcap.partial",
        description=__doc__,
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="unfinished logs (*.mcap.partial)")
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        help="where to write (one FILE only; default: FILE without .partial)",
    )
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.add_argument("--json", action="store_true", help="one JSON object per file on stdout")
    p.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    from btsmc.recorders.mcap.recover import default_output, recover

    paths = [Path(f) for f in args.files]
    problems = []
    if args.output is not None and len(paths) > 1:
        problems.append(f"{args.output}: --output: names one file, but {len(paths)} were given")
    for p in paths:
        if not p.is_file():
            problems.append(f"{p}: FILE: no such file")
            continue
        with open(p, "rb") as f:
            if f.read(8) != b"\x89MCAP0\r\n":
                problems.append(f"{p}: FILE: not an MCAP file (no MCAP magic at its start)")
                continue
        out = args.output or default_output(p)
        if out.exists() and not args.force:
            problems.append(f"{out}: --output: exists (use --force to replace it)")
    if problems:
        raise common.BadInput(problems)
    for p in paths:
        result = recover(p, args.output, overwrite=args.force)
        if args.json:
            common.emit_json(vars(result))
        else:
            last = result.last_log_time_ns
            until = f"{last / 1e9:.4f} s" if last is not None else "no message"
            print(
                f"{result.source} -> {result.output}: {result.messages} messages on "
                f"{result.channels} channels, {result.metadata} metadata records, "
                f"up to {until} of simulated time (stopped: {result.stopped})",
                flush=True,
            )
    return common.EXIT_OK
