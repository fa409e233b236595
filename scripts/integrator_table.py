"""The table of docs/model.md#integrators: what each `integrator:` costs in accuracy on the
analytic plant. The paper's step (scenarios/paper_step.yaml, ideal actuation) for each
controller with the control step at 500 Hz, the physics stepped at 500 Hz by rk4, euler and
semi_implicit_euler, against rk4 at 10 kHz (the reference, the same control instants): the RMS
over the run of the difference of (phi, theta, psi [rad], z [m]) from the reference's, and the
tracking RMSE each gives beside the reference's.

    .venv/bin/python scripts/integrator_table.py [--duration 20] [--hz 500] [--order]
"""

from __future__ import annotations

import argparse

import numpy as np

from btsmc import CHANNELS
from btsmc.recorders.memory import MemoryRecorder
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from btsmc.vehicle import PROJECT_ROOT

SCENARIO = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
REFERENCE_HZ = 10_000
SCHEMES = ("rk4", "euler", "semi_implicit_euler")


def flown(controller: str, duration: float, physics_hz: float, control_hz: float, scheme: str):  # type: ignore[no-untyped-def]
    """(the (samples, 4) channels at every control step, the run's metrics)."""
    scenario = load_scenario(SCENARIO).derive(
        duration=duration,
        timestep=1.0 / physics_hz,
        control_period=1.0 / control_hz,
        integrator=scheme,
        **{"controller.type": controller, "log.rate": None},
    )
    rec = MemoryRecorder()
    result = simulate(scenario, recorders=[rec])
    return rec.x, result


def print_order(duration: float, hz: float) -> None:
    """Each Euler's RMS departure from the reference over all four channels with the physics at
    hz, 2 hz and 4 hz (control at hz): a first-order scheme halves it with each halved step."""
    for controller in ("pid", "btsmc"):
        ref, _ = flown(controller, duration, REFERENCE_HZ, hz, "rk4")
        for scheme in SCHEMES[1:]:
            errors = [
                float(
                    np.sqrt(
                        np.mean((flown(controller, duration, k * hz, hz, scheme)[0] - ref) ** 2)
                    )
                )
                for k in (1, 2, 4)
            ]
            print(f"{controller} {scheme}: " + ", ".join(f"{e:.2e}" for e in errors))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="the run [s]")
    parser.add_argument("--hz", type=float, default=500.0, help="physics and control rate [Hz]")
    parser.add_argument(
        "--order",
        action="store_true",
        help="instead: each Euler's RMS departure (all channels) at 1, 2 and 4 times --hz physics",
    )
    args = parser.parse_args()
    if args.order:
        print_order(args.duration, args.hz)
        return
    print(
        "| controller | integrator at "
        f"{args.hz:g} Hz | status | "
        + " | ".join(f"RMS diff {c}" for c in CHANNELS)
        + " | "
        + " | ".join(f"rmse {c}" for c in CHANNELS)
        + " |"
    )
    print("|" + "---|" * (3 + 2 * len(CHANNELS)))
    for controller in ("btsmc", "smc", "pid"):
        ref, ref_run = flown(controller, args.duration, REFERENCE_HZ, args.hz, "rk4")
        rows = [(f"rk4 at {REFERENCE_HZ:,} Hz (reference)", ref, ref_run)]
        for scheme in SCHEMES:
            rows.append((scheme, *flown(controller, args.duration, args.hz, args.hz, scheme)))
        for name, track, run in rows:
            n = min(len(track), len(ref))
            diff = np.sqrt(np.mean((track[:n] - ref[:n]) ** 2, axis=0))
            rmse = run.metrics["rmse"]
            print(
                f"| {controller} | {name} | {run.status} | "
                + " | ".join(f"{d:.2e}" for d in diff)
                + " | "
                + " | ".join(f"{rmse[c]:.5f}" for c in CHANNELS)
                + " |"
            )


if __name__ == "__main__":
    main()
