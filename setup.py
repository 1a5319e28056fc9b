"""Build hook: the shipped skill files travel inside the package.

People edit the interpreted skills in the top-level ``skills/`` folder (the seed's table of
skills). A built wheel carries copies of them as package data ``bas/skills_data/*.skill``,
copied here when the package is built, and read at run time through ``importlib.resources``
(``bas.skills.library.shipped_skill_dir``). Everything else is declared in pyproject.toml.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


class build_py_with_skills(build_py):
    def run(self):
        super().run()
        skills = sorted((HERE / "skills").glob("*.skill"))
        if not skills:
            raise SystemExit(f"no skill files in {HERE / 'skills'}: the wheel would ship none")
        target = Path(self.build_lib) / "bas" / "skills_data"
        target.mkdir(parents=True, exist_ok=True)
        for f in skills:
            shutil.copyfile(f, target / f.name)


setup(cmdclass={"build_py": build_py_with_skills})
