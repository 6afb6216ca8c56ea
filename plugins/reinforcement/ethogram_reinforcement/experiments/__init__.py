"""Reproductions of P3's claims, one command each (``python -m ethogram_reinforcement.experiments``).

``aliasing``, ``multigoal``, ``social``, ``planning``: each writes a Markdown table and PNG
figures to ``--out`` (default ``docs/reproductions/reinforcement``, relative to the current
directory: run from the repository root).
"""
