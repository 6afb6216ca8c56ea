"""Fixtures shared by the tests that install an example plugin as a user would."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest


@pytest.fixture(scope="module")
def install_example(tmp_path_factory):
    """pip-install a plugin folder into a fresh target; returns the environment to run with."""
    def install(folder) -> dict[str, str]:
        target = tmp_path_factory.mktemp("env") / "site-packages"
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
             "--no-build-isolation", "--disable-pip-version-check", "--target", str(target),
             str(folder)], check=True, capture_output=True)
        env = {**os.environ, "PYTHONPATH": str(target)}
        env.pop("ETHOGRAM_PLUGINS", None)
        return env

    return install
