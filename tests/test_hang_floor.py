"""``benchmarks/hang_floor.py``'s static joint moments are the Jacobian transpose of MuJoCo.

Truth: a force :math:`F` applied at the palm's grip point with ``mj_applyFT`` gives the generalised
force :math:`Q = J^T F` (MuJoCo's own Jacobian); projected on the actuators with MuJoCo's moment
matrix (``actuator_moment``, orthonormal gears on the joints' DOFs) it is the torque each actuator
would feel, :math:`M Q`. The benchmark's :math:`a \\cdot ((p - q) \\times F)` for the wrist (a hinge)
and the shoulder's three actuators (a ball joint) must equal it on random poses and forces, and an
actuator off the hand's chain (a knee) must see nothing.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np

from _climber_helpers import fresh_model, keyframe_data, moment_matrix, random_unit_quat

_SPEC = importlib.util.spec_from_file_location(
    "hang_floor", Path(__file__).resolve().parents[1] / "benchmarks" / "hang_floor.py"
)
assert _SPEC is not None and _SPEC.loader is not None
hang_floor = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(hang_floor)


def test_static_moments_equal_mujocos_jacobian_transpose_on_the_actuators() -> None:
    model = fresh_model()
    data = keyframe_data(model)
    rng = np.random.default_rng(13)
    names = [f"right_{dof}" for dof in ("wrist_flex", "shoulder_flex", "shoulder_abd", "shoulder_rot")]
    acts = [model.actuator(n).id for n in names]
    knee = model.actuator("right_knee_flex").id
    hand = model.body("right_hand").id
    for _ in range(5):
        # A random pose: every hinge within its range, every ball joint a random orientation.
        for j in range(model.njnt):
            adr = model.jnt_qposadr[j]
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                lo, hi = model.jnt_range[j]
                data.qpos[adr] = rng.uniform(lo, hi)
            elif model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
                data.qpos[adr : adr + 4] = random_unit_quat(rng)
        mujoco.mj_forward(model, data)
        point = data.xpos[hand] + rng.normal(scale=0.1, size=3)
        force = rng.normal(scale=300.0, size=3)
        qfrc = np.zeros(model.nv)
        mujoco.mj_applyFT(model, data, force, np.zeros(3), point, hand, qfrc)
        truth = moment_matrix(model, data) @ qfrc
        got = hang_floor.static_moments(model, data, point, force, acts)
        np.testing.assert_allclose(got, truth[acts], rtol=1e-9, atol=1e-9)
        assert np.abs(got).max() > 1.0  # a real load, not a trivially zero comparison
        assert truth[knee] == 0.0
