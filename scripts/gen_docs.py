"""Write the generated blocks of the README and docs/ from the commands that produce them.

A generated block sits between two markers in a Markdown file:

    <!-- gen:NAME -->
    ...the command's output, as this script writes it...
    <!-- /gen:NAME -->

Each block names the command it comes from. The cheap blocks (the command table from the argument
parser, the `--json` example, the plug-in example's output) are rerun by tests/unit/test_docs.py,
which fails when one is stale. The expensive ones (the paper's tables, the quick start's log
sizes) are written only on request and carry the date they were measured.

    python scripts/gen_docs.py --check            # exit 1 and name the stale cheap blocks
    python scripts/gen_docs.py --write            # rewrite the cheap blocks
    python scripts/gen_docs.py --write paper-tables quickstart-logs   # and expensive ones by name
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
"""the repository's root"""

MARKER = re.compile(
    r"(<!-- gen:(?P<name>[a-z0-9-]+) -->\n)(?P<body>.*?)(<!-- /gen:(?P=name) -->)", re.S
)
"""a generated block: its opening marker, its body and its closing marker"""

WALL_TIME = re.compile(r'("wall_s": ?)[0-9.eE+-]+|(wall=)[0-9.]+( s)')
"""wall-clock times, which differ from run to run: left out of the staleness check"""


def btsmc(*args: str, env: dict[str, str] | None = None) -> str:
    """Run `btsmc ARGS` from the repository's root with this interpreter; its stdout."""
    full_env = {**os.environ, **(env or {})}
    done = subprocess.run(
        [sys.executable, "-m", "btsmc", *args],
        cwd=ROOT,
        env=full_env,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise RuntimeError(f"btsmc {' '.join(args)}: exit {done.returncode}: {done.stderr}")
    return done.stdout


def console(lines: list[tuple[str, str]]) -> str:
    """A ```console block: each command after `$ `, then its output."""
    out = ["```console"]
    for command, output in lines:
        out.append(f"$ {command}")
        out.extend(output.rstrip("\n").splitlines())
    out.append("```")
    return "\n".join(out) + "\n"


# --- the command table, from the argument parser ---------------------------------------------


def _usage(parser: argparse.ArgumentParser) -> str:
    text = parser.format_usage().removeprefix("usage: ").replace(" [-h]", "")
    return " ".join(text.split())


def command_table() -> str:
    """One row per command: its usage line, as argparse prints it, and its one-line help."""
    from btsmc.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {a.dest: a.help for a in sub._choices_actions}
    rows = ["| command | what it does |", "|---|---|"]
    for name, p in sub.choices.items():
        usage = _usage(p).replace("|", "\\|")
        rows.append(f"| `{usage}` | {helps.get(name) or ''} |")
    return "\n".join(rows) + "\n"


# --- cheap examples, rerun by the tests -----------------------------------------------------

JSON_EXAMPLE = ("run", "scenarios/pid_step.yaml", "--no-log", "--json")


def json_example() -> str:
    """`btsmc run scenarios/pid_step.yaml --no-log --json`: its one line."""
    return console([("btsmc " + " ".join(JSON_EXAMPLE), btsmc(*JSON_EXAMPLE))])


PLUGIN_DIR = "examples/my_controller"


def plugin_example() -> str:
    """The example controller validated and flown by module path."""
    env = {"PYTHONPATH": PLUGIN_DIR}
    scenario = f"{PLUGIN_DIR}/pd_step.yaml"
    return console(
        [
            (f"export PYTHONPATH={PLUGIN_DIR}", ""),
            (f"btsmc validate {scenario}", btsmc("validate", scenario, env=env)),
            (f"btsmc run {scenario} --no-log", btsmc("run", scenario, "--no-log", env=env)),
        ]
    ).replace("\n\n", "\n")


def paper_tuning_on_rotors() -> str:
    """Section 4's gains (`tuning: paper`) on MuJoCo within the rotor limits, SMC and BTSMC."""
    from btsmc.scenario import load_scenario

    base = load_scenario(ROOT / "scenarios" / "paper_step.yaml")
    said = []
    with tempfile.TemporaryDirectory() as tmp:
        for controller in ("smc", "btsmc"):
            scenario = base.derive(
                plant="mujoco",
                actuation="rotors",
                controller={"type": controller, "params": {"tuning": "paper"}},
            )
            path = Path(tmp) / f"{controller}.yaml"
            path.write_text(scenario.text, encoding="utf-8")
            line = subprocess.run(
                [sys.executable, "-m", "btsmc", "run", str(path), "--no-log", "--json"],
                cwd=ROOT,
                capture_output=True,
                text=True,
                check=False,
            ).stdout
            run = json.loads(line)
            share = 100.0 * run["metrics"]["saturation_share"]["any_rotor"]
            said.append(
                f"{controller.upper()} `{run['status']}` ({run.get('message') or 'to the end'}), "
                f"a rotor saturated {share:.1f} % of the time"
            )
    return (
        "Measured with `btsmc run` on `scenarios/paper_step.yaml` changed to `plant: mujoco`, "
        "`actuation: rotors`, `controller.params.tuning: paper` (scripts/gen_docs.py; the tests "
        f"rerun it): {'; '.join(said)}.\n"
    )


POLICY_EXAMPLE = ("examples/policy_vs_btsmc.py", "--duration", "5")


def policy_example() -> str:
    """The dm_control environment's example: a linear policy and BTSMC, 5 s episodes."""
    done = subprocess.run(
        [sys.executable, *POLICY_EXAMPLE],
        cwd=ROOT,
        env={**os.environ, "MUJOCO_GL": "disable"},
        capture_output=True,
        text=True,
        check=True,
    )
    return console([("MUJOCO_GL=disable python " + " ".join(POLICY_EXAMPLE), done.stdout)])


# --- expensive results, written on request ---------------------------------------------------


def _today() -> str:
    return datetime.date.today().isoformat()


def _paper_rows(lines: str) -> dict[tuple[str, str], dict]:
    rows = {}
    for line in lines.splitlines():
        if line.strip():
            obj = json.loads(line)
            rows[(obj["scenario"], obj["controller"])] = obj
    return rows


def _paper_markdown(command: tuple[str, ...], output: str, measured: str) -> str:
    from btsmc import CHANNELS
    from btsmc.paper import CONTROLLER_LABELS, CONTROLLER_ORDER, PAPER_TABLES

    rows = _paper_rows(output)
    symbol = {"phi": "φ", "theta": "θ", "psi": "ψ", "z": "z"}
    out = [
        f"Measured {_today()} with `btsmc {' '.join(command)}`{measured} "
        "(`python scripts/gen_docs.py --write NAME` writes these tables; the tests do not rerun "
        "them). Each cell: ours [paper, ×ours/paper]; the disturbed runs have no paper value.",
        "",
    ]
    for experiment, (title, paper) in PAPER_TABLES.items():
        for disturbed in ("", "-disturbed"):
            name = experiment + disturbed
            caption = "" if disturbed else f" (the paper's {title})"
            out += [f"RMSE, `{name}`{caption}:", ""]
            out.append(
                "| channel | " + " | ".join(CONTROLLER_LABELS[c] for c in CONTROLLER_ORDER) + " |"
            )
            out.append("|---|" + "---|" * len(CONTROLLER_ORDER))
            for ch in CHANNELS:
                cells = []
                for c in CONTROLLER_ORDER:
                    ours = rows[(name, c)]["metrics"]["rmse"][ch]
                    cell = f"{ours:.5f}"
                    if not disturbed:
                        p = paper[c][ch]
                        cell += f" [{p:.5f}, ×{ours / p:.2f}]"
                    cells.append(cell)
                out.append(f"| {symbol[ch]} | " + " | ".join(cells) + " |")
            shares = [
                100.0 * rows[(name, c)]["metrics"]["saturation_share"]["any_rotor"]
                for c in CONTROLLER_ORDER
            ]
            if any(shares):
                out.append("| sat. % | " + " | ".join(f"{s:.2f}" for s in shares) + " |")
            status = [f"{c} {rows[(name, c)]['status']}" for c in CONTROLLER_ORDER]
            if any(not s.endswith(" ok") for s in status):
                out += ["", "Status: " + ", ".join(status) + "."]
            out.append("")
    return "\n".join(out)


def paper_tables() -> str:
    """The paper's setting (analytic, ideal): `btsmc paper --json`, timed, its logs measured."""
    command = ("paper", "--json")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        output = btsmc(*command, "--log-dir", tmp)
        wall = time.perf_counter() - t0
        size = sum(p.stat().st_size for p in Path(tmp).glob("*.mcap"))
    load = os.getloadavg()[1]
    measured = (
        f": the 12 runs, one after another, took {wall:.0f} s on this project's shared 2-core "
        f"machine (5-minute load average {load:.1f} at the end) and wrote {_mb(size)} of logs "
        "(`--no-log` writes none)"
    )
    return _paper_markdown(command, output, measured)


def rotors_tables() -> str:
    """MuJoCo with real rotors: `btsmc paper --plant mujoco --actuation rotors --json --no-log`."""
    command = ("paper", "--plant", "mujoco", "--actuation", "rotors", "--json", "--no-log")
    return _paper_markdown(command, btsmc(*command), "")


def _mb(size: int) -> str:
    """A file size as people read it: 1.1 GB, 167 MB, 4.2 MB."""
    if size >= 1e9:
        return f"{size / 1e9:.1f} GB"
    return f"{size / 1e6:.0f} MB" if size >= 10e6 else f"{size / 1e6:.1f} MB"


def quickstart_logs() -> str:
    """The logs the quick start's `btsmc run scenarios/*.yaml` writes: how many, how large."""
    with tempfile.TemporaryDirectory() as tmp:
        files = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "scenarios").glob("*.yaml"))
        btsmc("run", *files, "--log-dir", tmp, "--json")
        sizes = [p.stat().st_size for p in Path(tmp).glob("*.mcap")]
    return (
        f"The quick start's `btsmc run scenarios/*.yaml` writes {len(sizes)} MCAP logs under "
        f"`logs/`, {_mb(sum(sizes))} in all (each run {_mb(min(sizes))} to "
        f"{_mb(max(sizes))}; measured {_today()} with `python scripts/gen_docs.py --write "
        "quickstart-logs`).\n"
    )


@dataclass(frozen=True)
class Block:
    """One generated block: what writes it, and whether the tests rerun it."""

    produce: Callable[[], str]
    cheap: bool


BLOCKS: dict[str, Block] = {
    "commands": Block(command_table, cheap=True),
    "json-example": Block(json_example, cheap=True),
    "plugin-example": Block(plugin_example, cheap=True),
    "policy-example": Block(policy_example, cheap=True),
    "paper-tuning-on-rotors": Block(paper_tuning_on_rotors, cheap=True),
    "paper-tables": Block(paper_tables, cheap=False),
    "rotors-tables": Block(rotors_tables, cheap=False),
    "quickstart-logs": Block(quickstart_logs, cheap=False),
}

FILES = ("README.md", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").rglob("*.md")))
"""the Markdown files that may hold generated blocks, relative to ROOT"""


def blocks_in(text: str) -> list[str]:
    """The names of the generated blocks in `text`, in order."""
    return [m.group("name") for m in MARKER.finditer(text)]


def normalized(text: str) -> str:
    """`text` without its wall-clock times."""
    return WALL_TIME.sub(lambda m: (m.group(1) or m.group(2)) + "…" + (m.group(3) or ""), text)


def regenerate(text: str, names: set[str], cache: dict[str, str]) -> str:
    """`text` with the blocks named in `names` rewritten (each command run once per call)."""

    def body(m: re.Match[str]) -> str:
        name = m.group("name")
        if name not in BLOCKS:
            raise KeyError(f"unknown generated block {name!r}")
        if name not in names:
            return m.group(0)
        if name not in cache:
            cache[name] = BLOCKS[name].produce()
        fresh = m.group(1) + cache[name] + m.group(4)
        # a block that differs only in its wall-clock times is kept as it is
        return m.group(0) if normalized(fresh) == normalized(m.group(0)) else fresh

    return MARKER.sub(body, text)


def stale(names: set[str]) -> list[str]:
    """`FILE: NAME` for each block in `names` whose text differs from its command's output."""
    cache: dict[str, str] = {}
    out = []
    for f in FILES:
        text = (ROOT / f).read_text(encoding="utf-8")
        for m in MARKER.finditer(text):
            name = m.group("name")
            if name in names:
                fresh = regenerate(m.group(0), {name}, cache)
                if normalized(fresh) != normalized(m.group(0)):
                    out.append(f"{f}: {name}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="name the stale blocks, exit 1")
    parser.add_argument("--write", action="store_true", help="rewrite the blocks")
    parser.add_argument("names", nargs="*", help="blocks to include beside the cheap ones")
    args = parser.parse_args(argv)
    unknown = set(args.names) - set(BLOCKS)
    if unknown:
        parser.error(f"unknown blocks: {', '.join(sorted(unknown))}; known: {', '.join(BLOCKS)}")
    names = {n for n, b in BLOCKS.items() if b.cheap} | set(args.names)
    if args.check:
        found = stale(names)
        for line in found:
            print(f"stale: {line}", file=sys.stderr)
        return 1 if found else 0
    if args.write:
        cache: dict[str, str] = {}
        for f in FILES:
            path = ROOT / f
            text = path.read_text(encoding="utf-8")
            new = regenerate(text, names, cache)
            if new != text:
                path.write_text(new, encoding="utf-8")
                print(f"wrote {f}")
        return 0
    parser.error("give --check or --write")
    return 2


if __name__ == "__main__":
    sys.exit(main())
