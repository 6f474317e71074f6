"""Build hook: a wheel carries copies of the top-level configs/, experiments/ and docs/.

The project keeps one editable source of its YAML files, the top-level folders; at build
time they are copied into ``dualarm_cli/_data/`` so that an installed package finds its
default experiments from any working folder (:mod:`dualarm_cli.config.resources`), and the
``REPORT.md`` it writes links to docs that exist where it is installed. Editable installs
read the top-level folders directly.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithData(build_py):
    def run(self):
        super().run()
        here = Path(__file__).resolve().parent
        for folder in ("configs", "experiments", "docs"):
            target = Path(self.build_lib) / "dualarm_cli" / "_data" / folder
            shutil.copytree(here / folder, target, dirs_exist_ok=True)


setup(cmdclass={"build_py": BuildPyWithData})
