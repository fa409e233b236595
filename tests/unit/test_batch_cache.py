"""The batch kernels' numba cache key (btsmc/batch/cache.py, docs/batch.md): derived from the
source files of every function the kernels compile in, so that an edit of any of them, a
constant included, changes the key and drops the old machine code."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from btsmc.batch.cache import PACKAGE_ROOT, cache_key, kernel_sources

DOMAIN_MODULES = (
    "signals.py",
    "health.py",
    "envelope.py",
    "metrics.py",
    "mixer.py",
    "rotations.py",
    "controllers/base.py",
    "controllers/pid.py",
    "controllers/smc.py",
    "controllers/btsmc_law.py",
)

_KEY = "from btsmc.batch.cache import cache_key; print(cache_key())"


def _key_of_tree(root: Path) -> str:
    """The cache key computed by a fresh interpreter importing btsmc from `root`."""
    env = {**os.environ, "PYTHONPATH": str(root), "NUMBA_CACHE_DIR": str(root / "numba")}
    out = subprocess.run(
        [sys.executable, "-c", _KEY], cwd=root, env=env, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_every_domain_module_the_kernels_compile_in_is_a_source() -> None:
    names = {str(p.relative_to(PACKAGE_ROOT)) for p in kernel_sources()}
    for module in DOMAIN_MODULES:
        assert module in names, f"{module} missing from the derived sources {sorted(names)}"
    assert cache_key() == cache_key()


def test_editing_a_copied_constant_changes_the_key(tmp_path: Path) -> None:
    tree = tmp_path / "tree"
    shutil.copytree(PACKAGE_ROOT, tree / "btsmc", ignore=shutil.ignore_patterns("__pycache__"))
    before = _key_of_tree(tree)
    health = tree / "btsmc" / "health.py"
    text = health.read_text()
    assert "MAX_RATE_RAD_S = 1e3\n" in text
    health.write_text(text.replace("MAX_RATE_RAD_S = 1e3\n", "MAX_RATE_RAD_S = 2e3\n"))
    after = _key_of_tree(tree)
    assert before != after
    assert after == _key_of_tree(tree)  # and it is stable
