"""`btsmc validate FILE...`: check scenario files without running them."""

from __future__ import annotations

import argparse

from btsmc.cli import common


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="check scenario files", description=__doc__)
    p.add_argument("files", nargs="+", metavar="FILE", help="scenario YAML files")
    p.add_argument("--json", action="store_true", help="one JSON object per file on stdout")
    p.set_defaults(handler=main)


def main(args: argparse.Namespace) -> int:
    from pathlib import Path

    from btsmc.scenario import ScenarioError, load_scenario

    status = common.EXIT_OK
    for f in args.files:
        try:
            s = load_scenario(Path(f))
        except ScenarioError as exc:
            common.error(str(exc))
            if args.json:
                common.emit_json({"file": f, "valid": False, "error": str(exc)})
            status = common.EXIT_BAD_INPUT
            continue
        if args.json:
            common.emit_json({"file": f, "valid": True, "scenario": s.name, "steps": s.n_steps})
        else:
            print(
                f"{f}: ok ({s.name}: {s.controller} on {s.plant}/{s.actuation}, {s.n_steps} steps)"
            )
    return status
