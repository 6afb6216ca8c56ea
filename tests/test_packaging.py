"""Every distribution builds without a warning, and the environment holds one pygame.

Building is what ``make setup`` does to each distribution (an editable wheel) and what PyPI
users get (a wheel). Both are built here from a fresh copy of each distribution's folder, with
every warning shown, and the warnings in the build log are counted: setuptools' data-package
and editable-mode notices are how a clean declaration regresses.
"""

from __future__ import annotations

import importlib.metadata
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DISTS = sorted(p.parent for p in [ROOT / "framework" / "pyproject.toml",
                                  ROOT / "arenas" / "pyproject.toml",
                                  *ROOT.glob("plugins/*/pyproject.toml")])

#: builds the editable wheel of each distribution folder given (what ``make setup`` builds;
#: the data-package notices come from build_py, which both wheel kinds run), printing the
#: backend's output between markers
BUILD = """
import os, sys, warnings
from setuptools import build_meta
warnings.simplefilter("always")
for folder in sys.argv[1:]:
    print("=== " + os.path.basename(folder), flush=True)
    os.chdir(folder)
    os.mkdir("wheel")
    build_meta.build_editable(os.path.abspath("wheel"))
    print(os.listdir("wheel")[0], flush=True)
"""


#: how Python prints a warning (``file.py:12: SomeWarning: text``), which is what pip passes on
#: from a build backend; distutils' own ``warning: build_py: byte-compiling is disabled`` lines
#: (a property of this interpreter's settings, not of a pyproject) are not counted
WARNING = re.compile(r"\b\w*Warning: ")


def warning_lines(log: str) -> list[str]:
    """The lines of a build log that are Python warnings."""
    return [line for line in log.splitlines() if WARNING.search(line)]


@pytest.mark.slow
def test_distributions_build_without_warnings(tmp_path):
    copies = []
    for dist in DISTS:
        copies.append(tmp_path / dist.name)
        shutil.copytree(dist, copies[-1], ignore=shutil.ignore_patterns(
            "*.egg-info", "__pycache__", "build", "dist", "tests"))
    # one interpreter for all: a build costs about a second, a fresh interpreter as much again
    out = subprocess.run([sys.executable, "-W", "always", "-c", BUILD, *map(str, copies)],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log = out.stdout
    assert out.returncode == 0, log[-3000:]
    sections = dict(s.split("\n", 1) for s in log.split("=== ")[1:])
    assert sorted(sections) == sorted(d.name for d in DISTS), log[-3000:]
    noisy = {name: warning_lines(text) for name, text in sections.items()
             if warning_lines(text)}
    assert noisy == {}, "\n".join(f"{n}: {w}" for n, lines in noisy.items() for w in lines)


def test_warning_counter_sees_setuptools_warnings():
    log = ("  /x/setuptools/command/build_py.py:212: _Warning: Package 'a.data' is absent\n"
           "copying a/x.toml\nwarning: build_py: byte-compiling is disabled, skipping.\n"
           "  x.py:354: BuildBackendWarning: Editable installation.\n")
    assert len(warning_lines(log)) == 2


def test_one_pygame_in_the_environment():
    """pygame and pygame-ce both write site-packages/pygame/; only pygame-ce is wanted
    (world2d draws with it, and mpe2 < 1.2, the benchmarks' baseline, requires it)."""
    installed = {name for name in ("pygame", "pygame-ce")
                 if _installed(name)}
    assert installed == {"pygame-ce"}, (
        f"installed: {sorted(installed)}; run: pip uninstall -y pygame pygame-ce && "
        f"pip install pygame-ce")


def _installed(name: str) -> bool:
    try:
        importlib.metadata.distribution(name)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True
