"""Vectorised quaternion and rotation-matrix helpers, and the z-up to y-up change of axes.

Quaternions are MuJoCo's ``(w, x, y, z)`` with the Hamilton product; rotation matrices act on
column vectors (``world = R @ local``).
"""

from __future__ import annotations

import numpy as np

Z_UP_TO_Y_UP = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
r"""Proper rotation :math:`C` taking MuJoCo's z-up axes to the y-up axes of BVH and glTF, with the
climber facing +Z: :math:`(x, y, z) \mapsto (y, z, x)`. Up (+z) becomes +Y, the direction the
climber faces (+x, the wall normal pointing into the wall) becomes +Z (glTF's "front", Unity's and
Mixamo's forward), the climber's left (+y) becomes +X. Blender's BVH and glTF importers turn y-up
into z-up as :math:`(X, Y, Z) \mapsto (X, -Z, Y)`, so there a MuJoCo point :math:`(x, y, z)` lands
on :math:`(y, -x, z)`: the climber faces -Y, Blender's front view."""

Z_UP_TO_Y_UP_QUAT = np.array([0.5, -0.5, -0.5, -0.5])
""":data:`Z_UP_TO_Y_UP` as a unit quaternion ``(w, x, y, z)`` (a -120 degree turn about (1, 1, 1))."""


def to_y_up_quat(q: np.ndarray) -> np.ndarray:
    r"""Rotations ``(..., 4)`` given in MuJoCo axes, expressed in y-up axes: :math:`C R C^\top`.

    For a quaternion :math:`(w, v)` that is :math:`(w, C v)`.
    """
    out = np.array(q, dtype=np.float64, copy=True)
    out[..., 1:] = out[..., 1:] @ Z_UP_TO_Y_UP.T
    return out


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` (..., 3) rotated by unit quaternions ``q`` (..., 4), broadcast."""
    return np.einsum("...ij,...j->...i", quat_to_mat(q), v)


def quat_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The shortest-arc unit quaternion turning direction ``a`` onto direction ``b`` (3-vectors)."""
    a = np.asarray(a, dtype=np.float64) / np.linalg.norm(a)
    b = np.asarray(b, dtype=np.float64) / np.linalg.norm(b)
    axis = np.cross(a, b)
    c = float(np.dot(a, b))
    if np.linalg.norm(axis) < 1e-12:
        if c > 0:
            return np.array([1.0, 0.0, 0.0, 0.0])
        other = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        axis = np.cross(a, other)
        return np.append(0.0, axis / np.linalg.norm(axis))
    q = np.append(1.0 + c, axis)
    return q / np.linalg.norm(q)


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
