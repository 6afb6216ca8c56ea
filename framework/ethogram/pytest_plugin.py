"""pytest plugin shipped with the kernel: fixtures for component authors.

Installed with ``ethogram`` (entry point ``pytest11``), so any test suite gets:

``ethogram_pm``
    a fresh plugin manager with only the kernel's built-ins — register your inline test
    plugins into it; nothing installed leaks in.
``ethogram_installed_pm``
    a fresh plugin manager with every installed plugin, as the CLI sees them.
``rng``
    a ``numpy.random.Generator`` seeded from the test's name, so failures reproduce.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest


@pytest.fixture
def ethogram_pm():
    from ethogram.plugins import get_plugin_manager

    return get_plugin_manager(load_entrypoints=False, environ={})


@pytest.fixture
def ethogram_installed_pm():
    from ethogram.plugins import get_plugin_manager

    return get_plugin_manager(environ={})


@pytest.fixture
def rng(request) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(request.node.nodeid.encode()))
