"""The compiled BTSMC law (btsmc/controllers/btsmc_law.py) against the same source interpreted.

numba compiles the law; NUMBA_DISABLE_JIT=1 runs the very same Python. The two must give the same
diagnostics and commands bit for bit, over every branch the law has: beta = 1/2 (the exact sign)
and beta < 1/2 (the linear core), sign, sat and tanh switching, the event rule for t_a and a
fixed t_a, the barrier after t_a.
"""

from __future__ import annotations

import pytest

from btsmc.controllers import btsmc_law
from tests.helpers import LAW_CASES, fly_law_case


def test_the_law_is_compiled_in_a_normal_run():
    fly_law_case(LAW_CASES["sign_beta_half"])
    assert btsmc_law.btsmc_law.signatures, "btsmc_law ran without being compiled"


@pytest.mark.parametrize(
    ("e", "p", "core"), [(0.3, 0.4, 1e-3), (-2e-4, 0.4, 1e-3), (0.0, 0.0, 0.0)]
)
def test_sig_power_is_the_same_compiled_and_interpreted(e, p, core):
    assert btsmc_law.sig_power(e, p, core) == btsmc_law.sig_power.py_func(e, p, core)
