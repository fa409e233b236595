"""The batch kernels' numba cache key (btsmc/batch/cache.py, docs/batch.md): derived from the
source files of every function the kernels compile in, so that an edit of any of them, a
constant included, changes the key and drops the old machine code."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from btsmc.batch import cache
from btsmc.batch.cache import MARK, PACKAGE_ROOT, cache_key, fresh_cache, kernel_sources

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


def test_compiled_code_is_dropped_when_a_law_changes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    kernels = cache._cache_dirs(PACKAGE_ROOT / "batch")[-1]
    laws = cache._cache_dirs(PACKAGE_ROOT)[-1]  # btsmc/metrics.py's, btsmc/mixer.py's
    stale = [
        kernels / "analytic.advance-131.py311.nbi",
        kernels / "control.command-9.py311.1.nbc",
        laws / "metrics.accumulate-90.py311.nbi",
    ]
    other = [kernels / "elsewhere.f-1.py311.nbi", laws / "figures.g-3.py311.nbi"]
    for d in (kernels, laws):
        d.mkdir(parents=True, exist_ok=True)
        (d / MARK).write_text("the digest of older sources")
    for f in [*stale, *other]:
        f.write_bytes(b"old machine code")
    stamp = fresh_cache()
    assert not any(f.exists() for f in stale)
    assert all(f.exists() for f in other)  # not compiled into the kernels
    assert (kernels / MARK).read_text() == stamp == (laws / MARK).read_text()
    for f in stale:
        f.write_bytes(b"current machine code")
    assert fresh_cache() == stamp  # the same sources: kept
    assert all(f.exists() for f in stale)


def test_the_derivation_is_remembered_while_the_package_stands(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    key = fresh_cache()  # derived here (a new cache directory), and remembered
    assert key == cache_key()
    stamps = cache.package_stamps()
    assert "health.py" in stamps and "batch/cache.py" in stamps
    assert cache._remembered(stamps) == (kernel_sources(), key)
    assert fresh_cache() == key  # now from the memo
    mtime_ns, size = stamps["health.py"]
    assert cache._remembered({**stamps, "health.py": [mtime_ns + 1, size]}) is None  # an edit
    assert cache._remembered({**stamps, "new.py": [mtime_ns, size]}) is None  # a new file
