"""The driving example of docs/scenes/navigation.md runs as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

pytest.importorskip("ethogram_navigation")

PAGE = Path(__file__).resolve().parents[3] / "docs" / "scenes" / "navigation.md"


@pytest.mark.skipif(not PAGE.exists(), reason="not in the repository checkout")
def test_navigation_page_example_runs():
    code = re.search(r"```python\n(from ethogram import get_plugin_manager.*?)```",
                     PAGE.read_text(), re.S).group(1)
    code = code.replace("range(10_000)", "range(300)")
    namespace: dict = {}
    exec(compile(code, str(PAGE), "exec"), namespace)  # noqa: S102 - our own documentation
    assert namespace["controller"].learners()["a2"].decisions >= 1
