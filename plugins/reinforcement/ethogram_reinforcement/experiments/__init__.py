"""Reproductions of P3's claims, one command each.

Run as ``python -m ethogram_reinforcement.experiments <name>``.

``aliasing``, ``multigoal``, ``social``, ``planning``: each writes a Markdown table and PNG
figures to ``--out`` (default ``docs/reproductions/reinforcement``, relative to the current
directory: run from the repository root).
"""
