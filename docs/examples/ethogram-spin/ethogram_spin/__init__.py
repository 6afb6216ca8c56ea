"""ethogram-spin: the plugin of the "write a behavior plugin" tutorial."""

from ethogram_spin.behaviors import Spin

__all__ = ["Spin"]
