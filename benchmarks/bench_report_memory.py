"""Peak memory of `btsmc report` on a short and a long log: flat in the log's length.

Writes two logs of the same scenario that differ only in duration (default 10 s and 600 s; BTSMC
on the analytic plant with ideal actuation, 1e-3 s time step, every control step logged, so the
600 s log holds 600,000 samples with the controller's diagnostics), then runs
`python -m btsmc report LOG --json --out DIR` on each in a fresh subprocess and reads that
process's peak resident set from the kernel (`os.wait4`'s rusage). The report reads the log in
one pass and draws its figures from a bounded envelope (btsmc/report.py), so the long log's peak
should stay within TARGET_RATIO x the short one's. With --full it also measures, for contrast,
a process that reads each log whole with `btsmc.logread.read_log` (the full-array API) and
reports from it.

Usage: .venv/bin/python benchmarks/bench_report_memory.py [--seconds 10 600] [--timestep 1e-3]
       [--full] [--keep DIR] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_RATIO = 1.2

SCENARIO = """\
version: 1
name: report-memory-{seconds:g}s
duration: {seconds}
timestep: {timestep}
plant: analytic
actuation: ideal
controller:
  type: btsmc
references:
  phi:   {{type: sine, amplitude: 0.2, omega: 0.5}}
  theta: {{type: sine, amplitude: 0.2, omega: 0.5, phase: 1.5707963267948966}}
  psi:   {{type: step, value: 0.15}}
  z:     {{type: step, value: 0.02}}
"""

FULL_READER = """\
import sys
from btsmc.logread import read_log
from btsmc.report import report_run
from pathlib import Path
report = report_run(read_log(sys.argv[1]), Path(sys.argv[2]))
print(report.samples, report.matches_run)
"""


def peak_rss_mib(cmd: list[str]) -> tuple[float, float, str]:
    """(peak resident set [MiB], wall time [s], stdout) of `cmd` run to its end."""
    start = time.monotonic()
    with tempfile.TemporaryFile() as out:
        proc = subprocess.Popen(cmd, cwd=ROOT, stdout=out, stderr=subprocess.PIPE)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.monotonic() - start
        stderr = proc.stderr.read().decode() if proc.stderr else ""
        out.seek(0)
        stdout = out.read().decode()
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {stderr.strip()}")
    return usage.ru_maxrss / 1024.0, wall, stdout  # ru_maxrss is in KiB on Linux


def write_log(directory: Path, seconds: float, timestep: float) -> Path:
    scenario = directory / f"report_memory_{seconds:g}s.yaml"
    scenario.write_text(SCENARIO.format(seconds=seconds, timestep=timestep))
    done = subprocess.run(
        [sys.executable, "-m", "btsmc", "run", str(scenario), "--json",
         "--log-dir", str(directory / "logs")],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )  # fmt: skip
    if done.returncode != 0:
        raise SystemExit(f"btsmc run {scenario} failed ({done.returncode}): {done.stderr.strip()}")
    return Path(json.loads(done.stdout.splitlines()[-1])["log"])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument(
        "--seconds", type=float, nargs=2, default=(10.0, 600.0), metavar=("SHORT", "LONG")
    )
    p.add_argument("--timestep", type=float, default=1e-3, help="[s]")
    p.add_argument("--full", action="store_true", help="also the full-array reader (read_log)")
    p.add_argument(
        "--keep", type=Path, help="write the logs and figures here (default: a temp dir)"
    )
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        directory = args.keep or Path(tmp)
        directory.mkdir(parents=True, exist_ok=True)
        rows = []
        for seconds in args.seconds:
            log = write_log(directory, seconds, args.timestep)
            out = directory / f"figures_{seconds:g}s"
            cmd = [sys.executable, "-m", "btsmc", "report", str(log), "--json", "--out", str(out)]
            peak, wall, stdout = peak_rss_mib(cmd)
            report = json.loads(stdout.splitlines()[-1])
            row = {
                "seconds": seconds,
                "samples": report["samples"],
                "log_mib": log.stat().st_size / 2**20,
                "report_peak_mib": peak,
                "report_wall_s": wall,
                "matches_run": report["matches_run"],
            }
            if args.full:
                full = [sys.executable, "-c", FULL_READER, str(log), str(directory / "full")]
                row["full_reader_peak_mib"], row["full_reader_wall_s"], _ = peak_rss_mib(full)
            rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)
    short, long = rows
    ratio = long["report_peak_mib"] / short["report_peak_mib"]
    result = {"timestep_s": args.timestep, "runs": rows, "peak_ratio": ratio,
              "target": TARGET_RATIO, "ok": ratio <= TARGET_RATIO}  # fmt: skip
    if args.json:
        print(json.dumps(result))
    else:
        for r in rows:
            extra = (
                f", full-array reader peak {r['full_reader_peak_mib']:.0f} MiB"
                if "full_reader_peak_mib" in r
                else ""
            )
            print(
                f"{r['seconds']:g} s log ({r['samples']} samples, {r['log_mib']:.0f} MiB): "
                f"report peak {r['report_peak_mib']:.0f} MiB in {r['report_wall_s']:.1f} s, "
                f"metrics equal to the run's: {r['matches_run']}{extra}"
            )
        print(f"peak ratio long / short: {ratio:.3f} (target <= {TARGET_RATIO})")
    return 0 if result["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
