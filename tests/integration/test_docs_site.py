"""The docs site builds with `mkdocs build --strict` (CI runs it through this test), a broken link
or a missing page fails that build, and the README's and docs' quoted examples are what their
commands print today (scripts/gen_docs.py reruns them; wall-clock times aside)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import ROOT
from tests.unit.test_docs import gen_docs


def mkdocs_build(config: Path, site: Path) -> subprocess.CompletedProcess[str]:
    """`mkdocs build --strict` of `config` into `site`, with this interpreter."""
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "-f",
            str(config),
            "--site-dir",
            str(site),
        ],
        cwd=config.parent,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1"},
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )


@pytest.mark.slow
def test_the_site_builds_strict(tmp_path: Path) -> None:
    done = mkdocs_build(ROOT / "mkdocs.yml", tmp_path / "site")
    assert done.returncode == 0, done.stderr
    reference = (tmp_path / "site" / "reference" / "running" / "index.html").read_text("utf-8")
    assert "load_scenario" in reference  # mkdocstrings rendered the API reference
    assert (tmp_path / "site" / "metrics" / "index.html").exists()


@pytest.mark.slow
def test_a_broken_link_or_a_missing_page_fails_the_build(tmp_path: Path) -> None:
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    config = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    config = config.replace("paths: [.]", f"paths: [{ROOT}]")
    config += "  - Gone: gone.md\n"  # a nav entry whose page does not exist
    (tmp_path / "mkdocs.yml").write_text(config, encoding="utf-8")
    metrics = tmp_path / "docs" / "metrics.md"
    metrics.write_text(
        metrics.read_text(encoding="utf-8") + "\n[a broken link](no-such-page.md)\n"
        "[a broken anchor](model.md#no-such-heading)\n",
        encoding="utf-8",
    )
    done = mkdocs_build(tmp_path / "mkdocs.yml", tmp_path / "site")
    assert done.returncode != 0
    assert "no-such-page.md" in done.stderr
    assert "no-such-heading" in done.stderr
    assert "gone.md" in done.stderr


@pytest.mark.slow
@pytest.mark.parametrize(
    "block", ["json-example", "plugin-example", "policy-example", "paper-tuning-on-rotors"]
)
def test_the_quoted_example_is_what_its_command_prints(block: str) -> None:
    stale = gen_docs().stale({block})
    assert not stale, f"run `python scripts/gen_docs.py --write`: stale {stale}"
