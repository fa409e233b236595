"""Bad input through the real CLI: exit 2, one line naming the file and the field, nothing else.

Every file of tests/data/bad_scenarios/ (its manifest cases.yaml names the field each error line
must carry) goes through `btsmc run FILE --log-dir DIR --json` in a process of its own, with its
own working directory, stdout, stderr and exit status. To keep ~75 cases cheap, those processes
are forked from one that has imported the CLI once (`forked_cli`: the child runs the console
script's `entry()`, the same code as `btsmc`, and exits with its status); a sample of the corpus
also goes through a fresh `python -m btsmc` interpreter (`test_fresh_interpreter_sample`).
"""

from __future__ import annotations

import atexit
import io
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.helpers import BAD_MANIFEST, BAD_SCENARIOS, run_cli

PWNED = Path("/tmp/btsmc-bad-input-pwned")
"""python_object_tag.yaml would create this file if its tag were ever constructed"""
FRESH_SAMPLE = (
    "python_object_tag.yaml",
    "very_large.yaml",
    "negative_controller_gain.yaml",
    "model_rejected.yaml",
)
"""cases that also go through a fresh interpreter, one per layer of the loader"""

GOOD = """\
version: 1
name: good-one
duration: 0.01
timestep: 0.001
plant: analytic
controller: {type: pid}
references:
  phi: {type: step, value: 0.1}
  theta: {type: constant, value: 0.0}
  psi: {type: constant, value: 0.0}
  z: {type: constant, value: 0.0}
"""


@dataclass
class Outcome:
    returncode: int
    stdout: str
    stderr: str
    log_dir: Path
    cwd: Path


def forked_cli(args: list[str], cwd: Path) -> int:
    """Fork a child that runs the `btsmc` console script's entry() with `args` in `cwd`, its
    stdout and stderr going to cwd/.stdout and cwd/.stderr; return the child's pid."""
    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:  # the child: never return into pytest
        # a `btsmc` process of its own: none of pytest's exit handlers (entry()'s quick exit
        # runs the process's handlers, and the parent's would remove the parent's files)
        atexit._clear()
        os.chdir(cwd)
        for fd, name in ((1, ".stdout"), (2, ".stderr")):
            target = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(target, fd)
            os.close(target)
        sys.stdout = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), line_buffering=True)
        sys.stderr = io.TextIOWrapper(io.FileIO(2, "w", closefd=False), line_buffering=True)
        os.environ.pop("BTSMC_DEBUG", None)
        sys.argv = ["btsmc", *args]
        from btsmc.cli.main import entry

        try:
            entry()
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code)


def run_forked(args: list[str], cwd: Path) -> tuple[int, str, str]:
    """`btsmc ARGS` in a forked child (see forked_cli): (exit status, stdout, stderr)."""
    pid = forked_cli(args, cwd)
    _, status = os.waitpid(pid, 0)
    out, err = (cwd / ".stdout").read_text(), (cwd / ".stderr").read_text()
    (cwd / ".stdout").unlink()
    (cwd / ".stderr").unlink()
    return os.waitstatus_to_exitcode(status), out, err


@pytest.fixture(scope="module", autouse=True)
def cli_imported() -> None:
    from btsmc.cli.main import build_parser

    build_parser()  # import every command once, before forking


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Outcome]:
    """Every corpus file through `btsmc run`, each in its own process, cwd and log dir."""
    root = tmp_path_factory.mktemp("bad")
    PWNED.unlink(missing_ok=True)
    results: dict[str, Outcome] = {}
    running: dict[int, str] = {}

    def reap() -> None:
        pid, status = os.waitpid(-1, 0)
        name = running.pop(pid)
        cwd = root / name.replace(".", "_")
        out, err = (cwd / ".stdout").read_text(), (cwd / ".stderr").read_text()
        (cwd / ".stdout").unlink()
        (cwd / ".stderr").unlink()
        results[name] = Outcome(os.waitstatus_to_exitcode(status), out, err, cwd / "logs", cwd)

    for name in sorted(BAD_MANIFEST):  # three children at a time
        cwd = root / name.replace(".", "_")
        cwd.mkdir()
        args = ["run", str(BAD_SCENARIOS / name), "--log-dir", str(cwd / "logs"), "--json"]
        running[forked_cli(args, cwd)] = name
        if len(running) >= 3:
            reap()
    while running:
        reap()
    return results


def check_outcome(name: str, out: Outcome) -> None:
    """Exit 2, one line `FILE[:LINE]: FIELD: message`, nothing on stdout, no log, no litter."""
    expected = BAD_MANIFEST[name]
    path = str(BAD_SCENARIOS / name)
    assert out.returncode == 2, out.stderr
    assert "Traceback" not in out.stderr
    lines = out.stderr.splitlines()
    assert len(lines) == 1, out.stderr
    line = lines[0]
    assert line.startswith(path + ":"), line  # names the file
    if expected["field"] is not None:
        assert f": {expected['field']}: " in line, line  # names the field
    assert expected["message"] in line, line
    assert out.stdout == ""  # no JSON line: nothing ran
    assert not out.log_dir.exists() or not any(out.log_dir.iterdir())  # no log written
    assert sorted(p.name for p in out.cwd.iterdir() if p.name != "logs") == []  # no litter


@pytest.mark.parametrize("name", sorted(BAD_MANIFEST))
def test_bad_file_gets_one_line_and_exit_2(name: str, outcomes: dict[str, Outcome]) -> None:
    check_outcome(name, outcomes[name])


@pytest.mark.parametrize("name", FRESH_SAMPLE)
def test_fresh_interpreter_sample(name: str, tmp_path: Path) -> None:
    log_dir = tmp_path / "logs"
    p = run_cli(
        "run",
        str(BAD_SCENARIOS / name),
        "--log-dir",
        str(log_dir),
        "--json",
        cwd=tmp_path,
        timeout=120,
    )
    check_outcome(name, Outcome(p.returncode, p.stdout, p.stderr, log_dir, tmp_path))


def test_no_tag_was_ever_constructed(outcomes: dict[str, Outcome]) -> None:
    assert outcomes["python_object_tag.yaml"].returncode == 2
    assert not PWNED.exists()


def test_a_good_file_runs_when_another_is_bad(tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    good.write_text(GOOD, encoding="utf-8")
    log_dir = tmp_path / "logs"
    bad = [BAD_SCENARIOS / "nan_value.yaml", BAD_SCENARIOS / "duplicate_key.yaml"]
    p = run_cli(
        "run",
        str(good),
        *map(str, bad),
        "--log-dir",
        str(log_dir),
        "--json",
        cwd=tmp_path,
        timeout=120,
    )
    assert p.returncode == 2
    (run,) = (json.loads(line) for line in p.stdout.splitlines())  # the good file ran
    assert run["status"] == "ok"
    lines = p.stderr.splitlines()
    assert [ln.split(":")[0] for ln in lines] == [str(b) for b in bad]  # one line per bad file
    assert [f.name for f in log_dir.iterdir()] == [Path(run["log"]).name]


def test_validate_reports_every_bad_file_and_passes_the_good(tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    good.write_text(GOOD, encoding="utf-8")
    bad = [
        BAD_SCENARIOS / "unknown_top_key.yaml",
        BAD_SCENARIOS / "alias_bomb.yaml",
        BAD_SCENARIOS / "directory.yaml",
    ]
    p = run_cli("validate", str(good), *map(str, bad), cwd=tmp_path, timeout=120)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert [ln.split(":")[0] for ln in p.stderr.splitlines()] == [str(b) for b in bad]
    assert p.stdout.startswith(f"{good}: ok")


def test_what_the_loader_fixes_found_is_accepted_when_right(tmp_path: Path) -> None:
    """Gaps the corpus found, from the good side: an enum parameter written as text, and a
    YAML 1.2 exponent without a dot (YAML 1.1 reads `1e-3` as a string)."""
    good = tmp_path / "good.yaml"
    text = GOOD.replace("{type: pid}", "{type: pid, params: {yaw_convention: paper, kp: 1e2}}")
    good.write_text(text.replace("timestep: 0.001", "timestep: 1e-3"), encoding="utf-8")
    code, out, err = run_forked(["validate", str(good), "--json"], tmp_path)
    assert code == 0, err
    assert '"valid":true' in out and '"steps":10' in out


def test_a_log_dir_that_is_a_file_is_bad_input(tmp_path: Path) -> None:
    good = tmp_path / "good.yaml"
    good.write_text(GOOD, encoding="utf-8")
    blocker = tmp_path / "not-a-dir"
    blocker.write_text("x")
    for log_dir in (blocker, blocker / "logs"):  # the file itself, or in the way
        args = ["run", str(good), "--log-dir", str(log_dir), "--json"]
        code, out, err = run_forked(args, tmp_path)
        assert code == 2, err
        assert err.count("\n") == 1
        assert err.startswith(f"{log_dir}: --log-dir: ") and "not a directory" in err
        assert out == ""
    assert blocker.read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.yaml", "not-a-dir"]


def test_a_missing_file_is_bad_input(tmp_path: Path) -> None:
    code, _, err = run_forked(["run", str(tmp_path / "nowhere.yaml"), "--no-log"], tmp_path)
    assert code == 2
    assert err.strip() == f"{tmp_path / 'nowhere.yaml'}: no such file"
