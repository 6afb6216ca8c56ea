"""Counter-based noise: the Python and the compiled implementations draw the same numbers."""

from __future__ import annotations

import numpy as np
import pytest

from ethogram_world2d import noise


@pytest.mark.parametrize("key", [0, 1, 12345, 2**62 + 7, 2**63 - 2])
def test_python_and_numba_noise_agree(key):
    from ethogram_world2d import _kernels

    for step in (0, 1, 999_999):
        for slot in (0, 3, 100):
            assert noise.uniform(key, step, slot) == _kernels.uniform(key, step, slot)
            assert noise.normal(key, step, slot) == pytest.approx(
                _kernels.normal(key, step, slot), abs=1e-12)


def test_noise_is_well_distributed():
    u = np.array([noise.uniform(7, s, 0) for s in range(4000)])
    z = np.array([noise.normal(7, s, 0) for s in range(4000)])
    assert 0 <= u.min() and u.max() < 1 and abs(u.mean() - 0.5) < 0.02
    assert abs(z.mean()) < 0.05 and abs(z.std() - 1) < 0.05
    assert noise.uniform(7, 1, 0) != noise.uniform(8, 1, 0) != noise.uniform(7, 2, 0)


def test_keys_differ_per_seed_robot_and_sensor():
    keys = {noise.derive_key(s, r, k) for s in range(3) for r in range(3) for k in ("a", "b")}
    assert len(keys) == 18 and all(0 <= k < 2**63 for k in keys)
