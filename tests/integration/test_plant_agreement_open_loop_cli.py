"""The plants' open-loop agreement through `btsmc compare`: at 1 rad it reports the divergence
with numbers and exit 0 (the tolerances are in tests/unit/test_plant_agreement_open_loop.py).
"""

from __future__ import annotations

from tests.helpers import run_cli


def test_cli_reports_one_radian_divergence_with_exit_zero(agreement_sine_file, tmp_path):
    import json

    proc = run_cli("compare", str(agreement_sine_file), "--json", "--no-log")
    assert proc.returncode == 0, proc.stderr
    (line,) = proc.stdout.splitlines()
    out = json.loads(line)
    for target in ("analytic", "mujoco"):
        assert out["open_loop"][target]["divergence"]["phi"]["max_abs"] > 0.1
