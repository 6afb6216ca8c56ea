from ethogram.testing import check_behavior

from ethogram_spin import Spin


def test_spin_is_a_conformant_behavior():
    check_behavior(Spin)


def test_spin_is_installed(ethogram_installed_pm):
    assert ethogram_installed_pm.behaviors.get("spin") is Spin
