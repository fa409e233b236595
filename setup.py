"""Packaging beside pyproject.toml (which holds everything else): a wheel carries copies of the
bundled scenarios, the MJCF model and the Foxglove layouts as btsmc/_data/, where btsmc/data.py
finds them in a regular install (an editable install reads the repository's own)."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
BUNDLED = {"scenarios": ("*.yaml", "sweeps/*.yaml"), "models": ("*.xml",), "foxglove": ("*.json",)}
"""folders of the repository copied into the package, and the files of each"""


class BuildPyWithData(build_py):
    """build_py, then the BUNDLED files into <build_lib>/btsmc/_data/."""

    def run(self) -> None:
        super().run()
        target = Path(self.build_lib) / "btsmc" / "_data"
        for folder, patterns in BUNDLED.items():
            for pattern in patterns:
                for source in sorted((ROOT / folder).glob(pattern)):
                    copy = target / folder / source.relative_to(ROOT / folder)
                    copy.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(source, copy)


setup(cmdclass={"build_py": BuildPyWithData})
