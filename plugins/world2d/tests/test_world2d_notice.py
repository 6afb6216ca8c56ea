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


def test_time_outside_the_world_does_not_count(monkeypatch, capsys):
    """A replay resets and renders but never steps; a runner builds controllers between the
    reset and the first step: neither is compiling, so neither may trigger the notice."""
    _fresh(monkeypatch, 0.2)
    _notice.first_use_started()  # reset
    _notice.first_use_paused()  # reset returned
    time.sleep(0.4)  # the caller's own work
    _notice.first_use_started()  # first step
    _notice.first_use_finished()
    time.sleep(0.3)
    assert capsys.readouterr().err == ""


def test_slow_reset_and_step_add_up(monkeypatch, capsys):
    _fresh(monkeypatch, 0.2)
    _notice.first_use_started()
    time.sleep(0.12)
    _notice.first_use_paused()
    _notice.first_use_started()
    time.sleep(0.25)  # 0.37 s inside the world in all
    _notice.first_use_finished()
    assert capsys.readouterr().err == _notice.MESSAGE + "\n"
