"""Fixtures of the reinforcement plugin's tests."""

from __future__ import annotations

import pytest

import ethogram_reinforcement._plugin as plugin_module


@pytest.fixture
def reinforcement_pm(ethogram_pm):
    """A fresh plugin manager with the kernel built-ins and this plugin only."""
    ethogram_pm.add_plugin(plugin_module, "reinforcement")
    return ethogram_pm
