"""`btsmc schema [--check FILE...]`: print the scenario format's JSON Schema (Draft 2020-12).

With `--check`, validate scenario files against the schema instead (one line per file, exit 2
when one does not match). The schema checks the shape of a file, as an editor does while it is
typed; `btsmc validate` checks everything (the schema's checks and those a schema cannot make).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from btsmc.cli import common


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "schema", help="print the scenario format's JSON Schema", description=__doc__
    )
    p.add_argument(
        "--check",
        nargs="+",
        metavar="FILE",
        help="validate scenario files against the schema instead of printing it",
    )
    p.add_argument(
        "--output", "-o", type=Path, metavar="PATH", help="write the schema to PATH, not stdout"
    )
    p.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    from btsmc.schema import scenario_schema, schema_text

    if not args.check:
        text = schema_text()
        if args.output is None:
            sys.stdout.write(text)
        else:
            try:
                args.output.write_text(text, encoding="utf-8")
            except OSError as exc:
                raise common.BadInput([f"{args.output}: --output: {exc.strerror}"]) from None
        return common.EXIT_OK
    from btsmc.schema_check import check_file

    schema = scenario_schema()
    status = common.EXIT_OK
    for f in args.check:
        problems = check_file(Path(f), schema)
        if problems:
            status = common.EXIT_BAD_INPUT
            for line in problems:
                common.error(line)
        else:
            print(f"{f}: ok (matches the scenario schema)")
    return status
