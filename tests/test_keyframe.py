"""The ``start`` keyframe (issue: "a keyframe with the start pose: all four end effectors on the wall").

Truths: MuJoCo's kinematics at the keyframe (``site_xpos``, ``xmat``), its signed geom distance
(``mj_geomDistance``) and its contacts, and the joint limits of the compiled model.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import SIZES, fresh_model, keyframe_data, quat_angle, scene
from wallclimb.model.skeleton import EFFECTORS

TOUCH_MM = 3.0
"""An effector 'touches' the wall when its geom's surface is within this of the wall face."""


@pytest.mark.parametrize(("height_m", "mass_kg"), SIZES)
def test_effectors_on_the_wall_at_their_grips(height_m: float, mass_kg: float) -> None:
    m = fresh_model(height_m, mass_kg)
    d = keyframe_data(m)
    wall = m.geom("wall").id
    for e in EFFECTORS:
        site, geom = m.site(e).id, m.geom(e).id
        radius = m.geom_size[geom][0]
        p = d.site_xpos[site]
        # The effector site sits one geom radius in front of the wall face x = 0 ...
        np.testing.assert_allclose(p[0], -radius, atol=TOUCH_MM * 1e-3, err_msg=e)
        # ... at its grip site ...
        np.testing.assert_allclose(p, d.site_xpos[m.site(f"{e}_grip").id], atol=2e-3, err_msg=e)
        # ... and the effector's geom touches the wall without sinking into it.
        gap = mujoco.mj_geomDistance(m, d, geom, wall, 1.0, None)
        assert -1e-3 <= gap <= TOUCH_MM * 1e-3, (e, gap)
    # No geom of the climber is deep inside the wall or the floor.
    for i in range(d.ncon):
        assert d.contact.dist[i] > -1e-3, (m.geom(d.contact.geom[i, 0]).name, m.geom(d.contact.geom[i, 1]).name)
    for g in range(m.ngeom):
        if m.geom_bodyid[g] > 0 and m.geom_contype[g]:
            assert mujoco.mj_geomDistance(m, d, g, wall, 1.0, None) > -1e-3, m.geom(g).name
            assert mujoco.mj_geomDistance(m, d, g, m.geom("floor").id, 1.0, None) > -1e-3, m.geom(g).name


@pytest.mark.parametrize(("height_m", "mass_kg"), SIZES)
def test_start_pose_is_a_climbing_pose(height_m: float, mass_kg: float) -> None:
    m = fresh_model(height_m, mass_kg)
    d = keyframe_data(m)
    # Trunk upright, facing the wall (+x), in front of it.
    torso = d.xmat[m.body("torso").id].reshape(3, 3)
    np.testing.assert_allclose(torso, np.eye(3), atol=0.05)
    assert d.subtree_com[m.body("pelvis").id][0] < -0.05
    site = {e: d.site_xpos[m.site(e).id] for e in EFFECTORS}
    anchor = {j: d.xanchor[m.joint(j).id] for j in ("right_shoulder", "left_shoulder", "right_hip", "left_hip")}
    for side in ("right", "left"):
        assert site[f"{side}_hand"][2] > anchor[f"{side}_shoulder"][2]  # hands above the shoulders
        assert site[f"{side}_foot"][2] < anchor[f"{side}_hip"][2] - 0.2 * height_m  # feet well below the hips
    assert site["left_hand"][1] > 0 > site["right_hand"][1]  # left = +y
    assert site["left_foot"][1] > 0 > site["right_foot"][1]
    assert min(p[2] for p in site.values()) > 0.05  # feet off the floor: hanging on the wall


@pytest.mark.parametrize(("height_m", "mass_kg"), SIZES)
def test_keyframe_within_joint_limits(height_m: float, mass_kg: float) -> None:
    m = fresh_model(height_m, mass_kg)
    qpos = m.key("start").qpos
    for j in range(1, m.njnt):
        adr = m.jnt_qposadr[j]
        lo, hi = m.jnt_range[j]
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            assert lo <= qpos[adr] <= hi, m.joint(j).name
        else:
            q = qpos[adr : adr + 4]
            np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-5)
            assert quat_angle(q / np.linalg.norm(q), np.array([1.0, 0, 0, 0])) <= hi, m.joint(j).name
    d = keyframe_data(m)
    # Every grip connect is active (3 rows each) and satisfied at the keyframe: no jump on the first step.
    connects = [i for i in range(m.neq) if m.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT]
    assert len(connects) >= 4 and all(d.eq_active[connects])
    grips = [i for i in range(d.nefc) if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY]
    assert len(grips) == 3 * len(connects)
    np.testing.assert_allclose(d.efc_pos[grips], 0.0, atol=2e-5)


def test_grip_points_reported_by_the_builder_are_the_keyframe_sites() -> None:
    s = scene()
    d = keyframe_data(fresh_model())
    for e in EFFECTORS:
        np.testing.assert_allclose(s.grip_points[e], d.site_xpos[s.model.site(e).id], atol=2e-5)
