"""What the compiled engine needs to step a MuJoCo run from compiled code: the address of
libmujoco's `mj_step`, and views of the MjData's clock and warning counters.

The kernel (btsmc/batch/single.py) calls `mj_step` by address on the run's own MjModel and MjData
(`MjModel._address`, `MjData._address`), the very C function `mujoco.mj_step` calls: the same
physics, bit for bit, without a Python call per step.
"""

from __future__ import annotations

import ctypes
import struct
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

_PAGE = 4096
_MAX_OFFSET = 1 << 22


@cache
def mj_step_address() -> int:
    """The address of libmujoco's mj_step, from the library the `mujoco` package loads."""
    import mujoco

    folder = Path(mujoco.__file__).parent
    names = sorted(folder.glob("libmujoco*.so*")) + sorted(folder.glob("libmujoco*.dylib"))
    names += sorted(folder.glob("mujoco*.dll"))
    if not names:
        raise OSError(f"no libmujoco shared library in {folder}")
    lib = ctypes.CDLL(str(names[0]))
    address = ctypes.cast(lib.mj_step, ctypes.c_void_p).value
    if not address:
        raise OSError(f"{names[0]} has no mj_step")
    return int(address)


def mujoco_reachable() -> str | None:
    """Why compiled code cannot step MuJoCo here (no libmujoco with mj_step found, MjData.time
    not found), or None when it can."""
    import mujoco

    try:
        mj_step_address()
        _time_offset_for(mujoco.__version__)
    except OSError as exc:
        return f"MuJoCo cannot be stepped from compiled code here ({exc})"
    return None


def _offset_of(data: Any, value: float) -> int:
    """Where in the mjData struct the double `value`, written to data.time here, lies."""
    data.time = value
    needle = struct.pack("<d", value)
    got = b""
    while len(got) < _MAX_OFFSET:
        got += ctypes.string_at(data._address + len(got), _PAGE)
        k = got.find(needle)
        if k >= 0:
            return k
    raise OSError("MjData.time not found in the mjData struct")


@cache
def _time_offset_for(version: str) -> int:
    import mujoco

    model = mujoco.MjModel.from_xml_string("<mujoco/>")
    data = mujoco.MjData(model)
    first = _offset_of(data, 1.2345678901234567e300)
    second = _offset_of(data, -8.765432109876543e-301)
    if first != second:
        raise OSError("MjData.time has no fixed place in the mjData struct")
    return first


def time_view(data: Any) -> np.ndarray:
    """A (1,) float64 array over `data.time` [s] (valid while `data` lives)."""
    import mujoco

    offset = _time_offset_for(mujoco.__version__)
    view = np.ctypeslib.as_array((ctypes.c_double * 1).from_address(data._address + offset))
    saved = data.time
    data.time = 0.25
    ok = view[0] == 0.25
    data.time = saved
    if not ok:
        raise OSError("the view of MjData.time does not follow it")
    return view
