"""Every statement of ``docs/guarantees.md`` names a test, and every named test exists."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "guarantees.md"
REFERENCE = re.compile(r"`([\w/.-]+\.py)::(\w+)`")


def _statements() -> list[str]:
    """The bullets of the page (each a promise), continuation lines joined."""
    statements: list[str] = []
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        if line.startswith("- "):
            statements.append(line[2:])
        elif line.startswith("  ") and statements:
            statements[-1] += " " + line.strip()
        elif not line.strip() and statements and not statements[-1].endswith("\n"):
            statements[-1] += "\n"
    return [s.strip() for s in statements]


def test_every_statement_names_a_test():
    statements = _statements()
    assert len(statements) >= 15
    for statement in statements:
        assert REFERENCE.search(statement), f"no test named for: {statement[:80]}..."


def test_every_named_test_exists():
    references = REFERENCE.findall(PAGE.read_text(encoding="utf-8"))
    assert len(references) >= 20
    for path, name in references:
        source = ROOT / path
        assert source.is_file(), f"{path} does not exist"
        assert re.search(rf"^def {name}\(", source.read_text(encoding="utf-8"), re.M), \
            f"{path} has no test {name}"


def test_the_page_is_in_the_navigation():
    assert "guarantees.md" in (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
