"""Every installed component passes its kind's conformance check — one test id per component."""

from __future__ import annotations

import pytest

from ethogram.plugins import get_plugin_manager
from ethogram.registry import KINDS
from ethogram.testing import check_registered

_PM = get_plugin_manager(environ={})
COMPONENTS = [(kind, name) for kind in KINDS for name in _PM.registry(kind)]


def test_no_installed_plugin_is_broken():
    broken = {i.name: i.error for i in _PM.plugin_infos() if i.status == "broken"}
    assert broken == {}


@pytest.mark.parametrize("kind, name", COMPONENTS, ids=[f"{k}:{n}" for k, n in COMPONENTS])
def test_component_conforms(kind, name):
    check_registered(_PM, kind, name)
