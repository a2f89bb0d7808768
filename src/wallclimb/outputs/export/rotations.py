"""Vectorised quaternion and rotation-matrix helpers, and the z-up to y-up change of axes.

Quaternions are MuJoCo's ``(w, x, y, z)`` with the Hamilton product; rotation matrices act on
column vectors (``world = R @ local``).
"""

from __future__ import annotations

import numpy as np

Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
r"""Proper rotation :math:`C` (a -90 degree turn about x) taking MuJoCo's z-up axes to the y-up axes of
BVH and glTF: :math:`(x, y, z) \mapsto (x, z, -y)`. Up (+z) becomes +Y, the wall normal (+x) stays +X,
the climber's left (+y) becomes -Z. Blender's and glTF importers undo exactly this turn, so a
climb imported into a z-up tool has MuJoCo's coordinates again."""

Z_UP_TO_Y_UP_QUAT = np.array([np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0])
""":data:`Z_UP_TO_Y_UP` as a unit quaternion ``(w, x, y, z)``."""


def quat_conj(q: np.ndarray) -> np.ndarray:
    """Conjugate (the inverse of a unit quaternion), over the last axis."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    r"""Hamilton product :math:`a \otimes b` (rotate by ``b``, then by ``a``), broadcast over leading axes."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)``."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=-2,
    )


def continuous_quats(q: np.ndarray) -> np.ndarray:
    r"""Flip signs along axis 0 so that consecutive quaternions are in the same hemisphere.

    :math:`q` and :math:`-q` are the same rotation; interpolating between neighbours that differ in
    sign would turn the long way round. Each row is negated when its dot product with the (already
    corrected) previous row is negative.
    """
    out = np.array(q, dtype=np.float64, copy=True)
    for i in range(1, out.shape[0]):
        flip = np.sum(out[i] * out[i - 1], axis=-1) < 0
        out[i][flip] *= -1.0
    return out


def euler_zxy_deg(r: np.ndarray) -> np.ndarray:
    r"""Intrinsic Z-X-Y Euler angles (degrees) of rotation matrices ``(..., 3, 3)``.

    Solves :math:`R = R_z(a) R_x(b) R_y(c)`, the rotation that BVH's ``Zrotation Xrotation Yrotation``
    channels encode. Expanding the product gives :math:`R_{21} = \sin b`,
    :math:`(R_{01}, R_{11}) = \cos b\,(-\sin a, \cos a)` and :math:`(R_{20}, R_{22}) = \cos b\,(-\sin c, \cos c)`,
    hence :math:`b = \operatorname{atan2}(R_{21}, \sqrt{R_{01}^2 + R_{11}^2})`,
    :math:`a = \operatorname{atan2}(-R_{01}, R_{11})`, :math:`c = \operatorname{atan2}(-R_{20}, R_{22})`.
    At gimbal lock (:math:`\cos b \approx 0`) only :math:`a \pm c` is defined: :math:`c = 0` and
    :math:`a = \operatorname{atan2}(R_{10}, R_{00})`. The angles reproduce :math:`R` to rounding.

    Returns:
        ``(..., 3)`` angles ``(a, b, c)`` about Z, X, Y.
    """
    cb = np.hypot(r[..., 0, 1], r[..., 1, 1])
    b = np.arctan2(r[..., 2, 1], cb)
    locked = cb < 1e-9
    a = np.where(locked, np.arctan2(r[..., 1, 0], r[..., 0, 0]), np.arctan2(-r[..., 0, 1], r[..., 1, 1]))
    c = np.where(locked, 0.0, np.arctan2(-r[..., 2, 0], r[..., 2, 2]))
    return np.degrees(np.stack([a, b, c], axis=-1))
