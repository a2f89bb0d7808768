"""The pose metric of the state machines (paper Sec. IV-B, "a simple orientation metric").

Truth: the rotation angle the test itself applies to one joint (composing MuJoCo quaternions), and
MuJoCo's forward kinematics (``xquat``) of the resulting configuration.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from _climber_helpers import axis_angle_quat, fresh_model, quat_mul, random_unit_quat
from oracles.pose_metric import pose_metric
from wallclimb.climbing.poses import resolve_poses
from wallclimb.control.pose_metric import PoseMetric, relative_orientations
from wallclimb.model.climber import ClimberModel
from wallclimb.model.pose import set_pose
from wallclimb.model.skeleton import EFFECTORS


def _xquat(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    return data.xquat.copy()


def _setup(effector: str, kind: str = "hold") -> tuple[mujoco.MjModel, np.ndarray, PoseMetric, np.ndarray]:
    model = fresh_model()
    climber = ClimberModel(model)
    e = climber.effector(effector)
    base = model.key("start").qpos.copy()
    pose = resolve_poses()[effector].pose(kind)
    metric = PoseMetric(e, relative_orientations(model, base, e, pose))
    desired = base.copy()
    set_pose(model, desired, pose)
    return model, desired, metric, e.chain


@pytest.mark.parametrize("effector", EFFECTORS)
@pytest.mark.parametrize("kind", ["swing", "hold"])
def test_zero_at_the_desired_pose(effector: str, kind: str) -> None:
    model, desired, metric, _ = _setup(effector, kind)
    assert pose_metric(metric, _xquat(model, desired)) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("effector", EFFECTORS)
@pytest.mark.parametrize("angle_deg", [3.0, 20.0, 75.0])
def test_equals_the_angle_one_joint_is_turned_by(effector: str, angle_deg: float) -> None:
    model, desired, metric, _ = _setup(effector)
    side, part = effector.split("_")
    angle = math.radians(angle_deg)
    rng = np.random.default_rng(int(angle_deg))
    # Ball joint (shoulder / hip): turn it by `angle` about a random axis, in its child frame.
    ball = model.joint(f"{side}_{'shoulder' if part == 'hand' else 'hip'}").id
    adr = model.jnt_qposadr[ball]
    turned = desired.copy()
    turned[adr : adr + 4] = quat_mul(desired[adr : adr + 4], axis_angle_quat(rng.normal(size=3), angle))
    assert pose_metric(metric, _xquat(model, turned)) == pytest.approx(angle, rel=1e-6)
    # Hinge (elbow / knee): every part beyond it turns by exactly `angle` relative to the parent.
    hinge = model.joint(f"{side}_{'elbow' if part == 'hand' else 'knee'}").id
    bent = desired.copy()
    hi = model.jnt_range[hinge][1]
    q = bent[model.jnt_qposadr[hinge]]
    bent[model.jnt_qposadr[hinge]] = q + angle if q + angle <= hi else q - angle
    assert pose_metric(metric, _xquat(model, bent)) == pytest.approx(angle, rel=1e-6)
    # The distal joint (wrist / ankle) alone: only the hand or foot is off, by `angle`.
    distal = model.joint(f"{side}_{'wrist' if part == 'hand' else 'ankle'}").id
    tipped = desired.copy()
    hi = model.jnt_range[distal][1]
    q = tipped[model.jnt_qposadr[distal]]
    tipped[model.jnt_qposadr[distal]] = q + angle if q + angle <= hi else q - angle
    assert pose_metric(metric, _xquat(model, tipped)) == pytest.approx(angle, rel=1e-6)


@pytest.mark.parametrize("effector", EFFECTORS)
def test_invariant_to_the_parent_world_orientation(effector: str) -> None:
    """Turning the whole body, or the trunk joints above the limb, does not change the limb's metric."""
    model, desired, metric, _ = _setup(effector)
    rng = np.random.default_rng(3)
    off = desired.copy()
    knee_or_elbow = model.joint(f"{effector.split('_')[0]}_{'elbow' if effector.endswith('hand') else 'knee'}").id
    off[model.jnt_qposadr[knee_or_elbow]] += 0.3
    reference = pose_metric(metric, _xquat(model, off))
    for _ in range(3):
        moved = off.copy()
        moved[0:3] += rng.normal(size=3)
        moved[3:7] = random_unit_quat(rng)  # root orientation
        spine = model.jnt_qposadr[model.joint("spine").id]
        moved[spine : spine + 4] = axis_angle_quat(rng.normal(size=3), 0.4)  # trunk above the arms
        assert pose_metric(metric, _xquat(model, moved)) == pytest.approx(reference, rel=1e-9, abs=1e-9)
    assert reference == pytest.approx(0.3, rel=1e-6)


def test_other_limbs_do_not_count() -> None:
    model, desired, metric, _ = _setup("right_hand")
    other = desired.copy()
    for joint in ("left_elbow", "right_knee", "left_knee"):
        other[model.jnt_qposadr[model.joint(joint).id]] += 0.5
    assert pose_metric(metric, _xquat(model, other)) == pytest.approx(0.0, abs=1e-6)


def test_quaternion_product_is_mujocos() -> None:
    """``quat_multiply`` (used for the desired relative orientations) equals ``mju_mulQuat``, broadcast."""
    from wallclimb.control.pose_metric import quat_multiply

    rng = np.random.default_rng(11)
    a = np.array([random_unit_quat(rng) for _ in range(6)])
    b = np.array([random_unit_quat(rng) for _ in range(6)])
    np.testing.assert_allclose(quat_multiply(a, b), [quat_mul(x, y) for x, y in zip(a, b, strict=True)], atol=1e-15)
    np.testing.assert_allclose(quat_multiply(a[0], b), [quat_mul(a[0], y) for y in b], atol=1e-15)


@pytest.mark.parametrize("effector", ["left_hand", "right_foot"])
def test_desired_orientations_from_any_base_pose(effector: str) -> None:
    """Built on a base pose with the body turned anywhere, the metric is still 0 at the desired pose
    and still the angle a joint is turned by (the keyframe's near-axis-aligned trunk hides sign errors)."""
    model = fresh_model()
    e = ClimberModel(model).effector(effector)
    rng = np.random.default_rng(5)
    base = model.key("start").qpos.copy()
    base[3:7] = random_unit_quat(rng)
    spine = model.jnt_qposadr[model.joint("spine").id]
    base[spine : spine + 4] = axis_angle_quat(rng.normal(size=3), 0.5)
    pose = resolve_poses()[effector].pose("hold")
    metric = PoseMetric(e, relative_orientations(model, base, e, pose))
    desired = base.copy()
    set_pose(model, desired, pose)
    assert pose_metric(metric, _xquat(model, desired)) == pytest.approx(0.0, abs=1e-6)
    knee_or_elbow = model.joint(f"{effector.split('_')[0]}_{'elbow' if effector.endswith('hand') else 'knee'}").id
    desired[model.jnt_qposadr[knee_or_elbow]] -= 0.25
    assert pose_metric(metric, _xquat(model, desired)) == pytest.approx(0.25, rel=1e-6)
