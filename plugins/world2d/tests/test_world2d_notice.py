"""The one-line notice while the compiled kernels are first built, only when that is slow."""

from __future__ import annotations

import time

from ethogram_world2d import _notice


def _fresh(monkeypatch, after):
    monkeypatch.setattr(_notice, "_state", {"timer": None, "done": False})
    monkeypatch.setattr(_notice, "NOTICE_AFTER", after)


def test_a_slow_first_use_says_so_once(monkeypatch, capsys):
    _fresh(monkeypatch, 0.05)
    _notice.first_use_started()
    time.sleep(0.3)
    _notice.first_use_finished()
    _notice.first_use_started()  # a later world: no second notice
    time.sleep(0.2)
    err = capsys.readouterr().err
    assert err == _notice.MESSAGE + "\n"


def test_a_quick_first_use_is_silent(monkeypatch, capsys):
    _fresh(monkeypatch, 5.0)
    _notice.first_use_started()
    _notice.first_use_finished()
    time.sleep(0.05)
    assert capsys.readouterr().err == ""
