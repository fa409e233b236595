"""Numeric health of the run, checked once per physics step (docs/architecture.md, errors at
the edge).

A fault ends the run within the step it shows up in: status 'failed', exit 3, the log written up
to that point and closed, and one line naming the simulated time and the channel:

    t=0.412000 s: phi_rate ran away: |1013.2| rad/s >= 1000

The runaway bounds. A run that crosses one has left any meaning (the vehicle is tumbling or
falling away) long before the floats overflow; the bounds sit far outside every flight the
paper's scenarios fly (|angle| < 1.5 rad, |rate| < 30 rad/s, |z| < 10 m), so a healthy run never
meets them, and close enough that the run ends in milliseconds of simulated time once the state
diverges, before a non-finite value can reach the log or the controller:

  every channel and rate                  finite (not NaN, not +-inf)
  |phi'|, |theta'|, |psi'|  < MAX_RATE_RAD_S   = 1e3 rad/s  (about 160 turns per second)
  |psi|                     < MAX_YAW_RAD      = 1e4 rad    (1600 turns: a yaw spin-up)
  |z|                       < MAX_POSITION_M   = 1e4 m
  |z'|                      < MAX_SPEED_M_S    = 1e3 m/s    (three times the speed of sound)
  phi, theta                finite only: the Euler angles are wrapped, so they cannot run away
                            (their rates can, and are bounded)

x and y are neither controlled nor bounded (the paper's loop has no x-y channel); they are logged.

MuJoCo's own warnings. MuJoCo checks its state in every step: a NaN, infinite or huge (> 1e10)
position (mjWARN_BADQPOS), velocity (BADQVEL) or acceleration (BADQACC) makes it reset the data
to the model's initial state, and a bad control (BADCTRL) is set to zero, both silently apart
from a printed warning. Either would let the run go on from a state it never reached, so any of
the four ends the run like a runaway, naming the quantity (qpos, qvel, qacc, ctrl) and the
degree of freedom or actuator. `install_mujoco_warning_handler()` routes MuJoCo's warning text
here (instead of stdout and a MUJOCO_LOG.TXT file in the working directory); each MuJoCo plant
has a `WarningWatch` on its own MjData, makes one cheap test per step (`pending()`: did any
warning come?) and only then reads its own counters (`check()`), so that two plants in one
process never take each other's warnings. Other warnings (inertia, contact or constraint
buffers full) do not end the run: each becomes one line on stderr.

The analytic plant's RK4 cannot reset itself: a stage that overflows (math.cos(inf) raises) is
turned into the same kind of HealthError by `overflow_fault()`.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from typing import Any

from btsmc.errors import RunError
from btsmc.state import State

MAX_RATE_RAD_S = 1e3
MAX_POSITION_M = 1e4
MAX_SPEED_M_S = 1e3
MAX_YAW_RAD = 1e4


class HealthError(RunError):
    """The run cannot go on: the message names the time and the channel."""


def healthy(s: Sequence[float]) -> bool:
    """True when the state `s`, in State's field order (t, phi, theta, psi, their rates, z,
    z_rate), is finite and within the runaway bounds above."""
    total = s[1] + s[2] + s[3] + s[4] + s[5] + s[6] + s[7] + s[8]
    return (
        math.isfinite(total)
        and -MAX_RATE_RAD_S < s[4] < MAX_RATE_RAD_S
        and -MAX_RATE_RAD_S < s[5] < MAX_RATE_RAD_S
        and -MAX_RATE_RAD_S < s[6] < MAX_RATE_RAD_S
        and -MAX_POSITION_M < s[7] < MAX_POSITION_M
        and -MAX_SPEED_M_S < s[8] < MAX_SPEED_M_S
        and -MAX_YAW_RAD < s[3] < MAX_YAW_RAD
    )


def check_state(s: State) -> None:
    """Raise HealthError if `s` is non-finite or past the runaway bounds (`healthy`)."""
    if not healthy(s):
        _explain(s)


def _explain(s: State) -> None:
    checks = (
        ("phi", s.phi, math.inf, "rad"),
        ("theta", s.theta, math.inf, "rad"),
        ("psi", s.psi, MAX_YAW_RAD, "rad"),
        ("phi_rate", s.phi_rate, MAX_RATE_RAD_S, "rad/s"),
        ("theta_rate", s.theta_rate, MAX_RATE_RAD_S, "rad/s"),
        ("psi_rate", s.psi_rate, MAX_RATE_RAD_S, "rad/s"),
        ("z", s.z, MAX_POSITION_M, "m"),
        ("z_rate", s.z_rate, MAX_SPEED_M_S, "m/s"),
    )
    for name, value, bound, unit in checks:
        if not math.isfinite(value):
            raise HealthError(f"t={s.t:.6f} s: {name} is not finite ({value})")
        if abs(value) >= bound:
            raise HealthError(f"t={s.t:.6f} s: {name} ran away: |{value:.6g}| {unit} >= {bound:g}")
    raise HealthError(f"t={s.t:.6f} s: the state is not finite")


# --- MuJoCo's warnings -------------------------------------------------------------------------


class _MujocoWarningText:
    """The process-wide end of MuJoCo's warning callback: how many came, and their texts.

    MuJoCo has one warning callback per process (`mujoco.set_mju_user_warning`); it only tells
    each plant that some MjData warned. Which one, and what, each plant reads from its own
    `data.warning` counters (`WarningWatch`), as dm_control's Physics does."""

    __slots__ = ("count", "installed", "texts")

    def __init__(self) -> None:
        self.count = 0
        self.texts: list[str] = []
        self.installed = False


MUJOCO_WARNINGS = _MujocoWarningText()
_KEEP_TEXTS = 100

# the warnings that end a run, and the quantity each names
_FATAL = {"mjWARN_BADQPOS": "qpos", "mjWARN_BADQVEL": "qvel", "mjWARN_BADQACC": "qacc"}


def _on_mujoco_warning(text: str) -> None:
    w = MUJOCO_WARNINGS
    w.count += 1
    w.texts.append(" ".join(text.split()))
    del w.texts[:-_KEEP_TEXTS]


def install_mujoco_warning_handler() -> int:
    """Route MuJoCo's warnings to `MUJOCO_WARNINGS` (process-wide; idempotent) instead of
    stdout and MUJOCO_LOG.TXT; return the warning count so far."""
    if not MUJOCO_WARNINGS.installed:
        import mujoco

        mujoco.set_mju_user_warning(_on_mujoco_warning)
        MUJOCO_WARNINGS.installed = True
    return MUJOCO_WARNINGS.count


class WarningWatch:
    """The warning counters of one MjData (`data.warning[i].number`), checked after a step.

    `pending()` is the cheap per-step test (did MuJoCo warn anywhere in this process since the
    last check?); `check(t)` then reads this instance's own counters: a fatal warning raises
    HealthError, any other new one of this instance becomes one line on stderr, and warnings of
    other MjData instances are left to them."""

    __slots__ = ("_data", "_global_seen", "_model", "_seen")

    def __init__(self, model: Any, data: Any) -> None:
        self._model = model
        self._data = data
        self._global_seen = install_mujoco_warning_handler()
        self._seen = [int(n) for n in data.warning.number]

    def reset(self) -> None:
        """Take the counters as they are now (after mj_resetData, say) as the new start."""
        self._global_seen = MUJOCO_WARNINGS.count
        self._seen = [int(n) for n in self._data.warning.number]

    def pending(self) -> bool:
        return MUJOCO_WARNINGS.count != self._global_seen

    def check(self, t: float) -> None:
        """Raise HealthError if this instance's data shows a numeric fault (bad qpos, qvel, qacc
        or ctrl) at simulated time `t` [s]; print its other new warnings; else nothing."""
        import mujoco

        self._global_seen = MUJOCO_WARNINGS.count
        model, warn = self._model, self._data.warning
        numbers = [int(n) for n in warn.number]
        new = [i for i, n in enumerate(numbers) if n > self._seen[i]]
        self._seen = numbers
        for enum_name, quantity in _FATAL.items():
            stat = warn[int(getattr(mujoco.mjtWarning, enum_name))]
            if int(getattr(mujoco.mjtWarning, enum_name)) in new:
                where = _dof_name(model, int(stat.lastinfo))
                raise HealthError(
                    f"t={t:.6f} s: {quantity}: MuJoCo found a NaN, infinite or huge (> 1e10) "
                    f"value at {where} and reset its data ({enum_name})"
                )
        bad_ctrl = int(mujoco.mjtWarning.mjWARN_BADCTRL)
        if bad_ctrl in new:
            info = int(warn[bad_ctrl].lastinfo)
            actuator = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, info)
            raise HealthError(
                f"t={t:.6f} s: ctrl: the command of actuator {actuator or info} is NaN, "
                "infinite or huge (> 1e10); MuJoCo zeroed it (mjWARN_BADCTRL)"
            )
        for i in new:
            name = mujoco.mjtWarning(i).name
            print(
                f"btsmc: MuJoCo warning at t={t:.6f} s: {name} (info {int(warn[i].lastinfo)})",
                file=sys.stderr,
                flush=True,
            )


def _dof_name(model: Any, dof: int) -> str:
    """'dof 3 (joint base_link_free, rotation x: channel phi)' and the like."""
    import mujoco

    if not 0 <= dof < model.nv:
        return f"dof {dof}"
    joint = int(model.dof_jntid[dof])
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint) or f"#{joint}"
    offset = dof - int(model.jnt_dofadr[joint])
    if model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE:
        axis = ("x", "y", "z", "rotation x", "rotation y", "rotation z")[offset]
        channel = ("x", "y", "z", "phi", "theta", "psi")[offset]
        return f"dof {dof} (joint {name}, {axis}: channel {channel})"
    return f"dof {dof} (joint {name})"


# --- the analytic plant ------------------------------------------------------------------------

ANALYTIC_STATE_NAMES = (
    "x",
    "y",
    "z",
    "x_rate",
    "y_rate",
    "z_rate",
    "phi",
    "theta",
    "psi",
    "phi_rate",
    "theta_rate",
    "psi_rate",
)


def overflow_fault(
    t: float,
    x: Sequence[float],
    rate: Callable[[Sequence[float]], Sequence[float]],
    exc: Exception,
) -> HealthError:
    """The HealthError for an RK4 step of the analytic model that overflowed at time `t` [s]:
    `x` is the 12-state the step started from (finite: it passed `check_state`), `rate(x)` its
    time derivative; the component that changes fastest names the channel."""
    try:
        k = list(rate(x))
    except (ValueError, OverflowError):
        k = [math.inf if not math.isfinite(v) else 0.0 for v in x]
    size = [abs(v) if math.isfinite(v) else math.inf for v in k]
    i = max(range(len(size)), key=size.__getitem__)
    return HealthError(
        f"t={t:.6f} s: {ANALYTIC_STATE_NAMES[i]}: the analytic model overflowed within one "
        f"step (its rate of change was {k[i]:.3g}; {exc})"
    )
