"""The table of docs/sensing.md#what-sensing-costs: each controller on
scenarios/rotors_sensors_wind.yaml, on the true state in still air (the file's `sensors:`,
`estimator:` and `wind:` removed), through the sensors and the estimator in still air (its
`wind:` removed: scenarios/rotors_sensors.yaml), through the sensors and the estimator in
the wind (the file as it is), and through the sensors and the `ekf` estimator in still air,
with RMSE, chattering and control effort per channel, and the
estimate's own RMSE.

    .venv/bin/python scripts/sensing_table.py [--plant mujoco|analytic]
"""

from __future__ import annotations

import argparse

from btsmc import CHANNELS
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from btsmc.vehicle import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "rotors_sensors_wind.yaml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plant", default=None, help="fly on this plant (default: the file's)")
    args = parser.parse_args()
    base = load_scenario(SCENARIO)
    print("| controller | seen | status | " + " | ".join(
        f"{m} {c}" for m in ("rmse", "chatter/s", "effort") for c in CHANNELS
    ) + " | estimate rmse phi, theta, psi, z |")  # fmt: skip
    print("|" + "---|" * (4 + 3 * len(CHANNELS)))
    for controller in ("pid", "smc", "btsmc"):
        windy = base.with_overrides(plant=args.plant, controller=controller)
        sensed = windy.derive(wind=None)
        truth = sensed.derive(sensors=None, estimator=None)
        rows = (
            ("truth", truth),
            ("sensors + complementary", sensed),
            ("sensors + complementary + wind", windy),
            ("sensors + ekf", sensed.derive(**{"estimator.type": "ekf"})),
        )
        for label, scenario in rows:
            result = simulate(scenario)
            m = result.metrics
            cells = [
                f"{m[k][c]:.4g}" for k in ("rmse", "chattering", "control_effort") for c in CHANNELS
            ]
            est = m.get("estimation_rmse")
            est_cell = ", ".join(f"{est[c]:.3g}" for c in CHANNELS) if est else "-"
            print(
                f"| {controller} | {label} | {result.status} | "
                + " | ".join(cells)
                + f" | {est_cell} |"
            )


if __name__ == "__main__":
    main()
