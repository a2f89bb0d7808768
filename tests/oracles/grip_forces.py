"""The grip-force meter's decoding in numpy: the oracle of the kernel's ``wc_grip_meter_update``."""

from __future__ import annotations

import mujoco
import numpy as np


def grip_forces(data: mujoco.MjData, eq_effector: np.ndarray, n_effectors: int) -> np.ndarray:
    """World-frame force (N) of every effector's grip constraints on it, shape ``(n_effectors, 3)``.

    The reference decoding (row by row, through ``efc_id``) of what :class:`GripForceMeter` sums.

    Args:
        data: Data after a step (``efc_force`` of the last solve).
        eq_effector: Per equality id, the effector index it grips for, or -1.
        n_effectors: Number of effectors.
    """
    out = np.zeros((n_effectors, 3))
    ne = int(data.ne)
    if ne == 0:
        return out
    rows = data.efc_force[:ne].reshape(-1, 3)
    ids = data.efc_id[:ne:3]
    eff = eq_effector[ids]
    keep = eff >= 0
    np.add.at(out, eff[keep], rows[keep])
    return out
