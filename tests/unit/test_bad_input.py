"""The bad-input corpus (tests/data/bad_scenarios/): every file listed in its manifest, each saying
which case it is. The corpus going through the CLI is tests/integration/test_bad_input_cli.py.
"""

from __future__ import annotations

from tests.helpers import BAD_MANIFEST, BAD_SCENARIOS


def test_the_corpus_is_large_and_every_file_is_listed() -> None:
    on_disk = {
        p.name for p in BAD_SCENARIOS.iterdir() if p.suffix == ".yaml" and p.name != "cases.yaml"
    }
    assert on_disk == set(BAD_MANIFEST)
    assert len(BAD_MANIFEST) >= 25
    for name in BAD_MANIFEST:  # each file says which case it is
        path = BAD_SCENARIOS / name
        head = (path / "README.md" if path.is_dir() else path).read_bytes()[:200]
        assert head.lstrip(b"\xff\xfe").replace(b"\x00", b"").startswith(b"# case: "), name
