"""The compiled climber (paper Sec. III): counts, tree, effectors, joint ranges, the MJCF files and the CLI.

Truths: MuJoCo's compiled model (counts, tree, ``jnt_range``, kinematics of ``mj_kinematics``),
published human ranges of motion, and the written files loaded back with ``MjModel.from_xml_path``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest

from _climber_helpers import (
    SIZES,
    fresh_model,
    grip_equalities,
    keyframe_data,
    moment_matrix,
    random_qpos,
    scene,
    warnings_set,
)
from wallclimb.cli.main import main
from wallclimb.control.pd import apply_gains, reference_scaled_gains
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.builder import SceneSpec, build_scene
from wallclimb.model.climber import ClimberModel
from wallclimb.model.pose import pose_angles, set_pose
from wallclimb.model.skeleton import EFFECTORS, HINGES

J = mujoco.mjtJoint
BODY_NAMES = {
    "pelvis",
    "torso",
    "head",
    *(f"{s}_{p}" for s in ("right", "left") for p in ("upper_arm", "forearm", "hand", "thigh", "shank", "foot")),
}


@pytest.mark.parametrize(("height_m", "mass_kg"), SIZES)
def test_counts_15_bodies_14_joints_26_dof(height_m: float, mass_kg: float) -> None:
    m = fresh_model(height_m, mass_kg)
    assert m.nbody - 1 == 15
    assert m.njnt - 1 == 14
    assert m.nv - 6 == 26
    assert m.nu == 26
    assert {m.body(b).name for b in range(1, m.nbody)} == BODY_NAMES
    types = list(m.jnt_type)
    assert types.count(J.mjJNT_FREE) == 1
    assert m.jnt_bodyid[types.index(J.mjJNT_FREE)] == m.body("pelvis").id
    assert m.body_parentid[m.body("pelvis").id] == 0
    assert types.count(J.mjJNT_BALL) == 6 and types.count(J.mjJNT_HINGE) == 8
    # Every non-root body has exactly one joint; nothing else is attached to the world.
    assert all(m.body_jntnum[b] == 1 for b in range(1, m.nbody))
    assert [b for b in range(1, m.nbody) if m.body_parentid[b] == 0] == [m.body("pelvis").id]


def test_actuators_one_per_dof_never_on_the_root() -> None:
    m = fresh_model()
    d = keyframe_data(m)
    assert all(m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT for a in range(m.nu))
    assert [m.actuator(a).name for a in range(m.nu)] == [h.name for h in HINGES]
    moment = moment_matrix(m, d)
    np.testing.assert_array_equal(moment[:, :6], 0.0)  # no actuator reaches the free root's 6 DOFs
    assert np.linalg.matrix_rank(moment[:, 6:]) == 26  # the 26 actuators span the 26 joint DOFs
    # The three actuators of a ball joint act along orthonormal axes (their gears).
    for j in range(m.njnt):
        if m.jnt_type[j] != J.mjJNT_BALL:
            continue
        gears = m.actuator_gear[m.actuator_trnid[:, 0] == j, :3]
        assert gears.shape == (3, 3)
        np.testing.assert_allclose(gears @ gears.T, np.eye(3), atol=1e-12)


def _path_joints(m: mujoco.MjModel, body: int, stop: int) -> set[int]:
    """Joints on the bodies from ``body`` up to (not including) ``stop``, walked in MuJoCo's tree."""
    out: set[int] = set()
    while body != stop and body > 0:
        out.update(j for j in range(m.njnt) if m.jnt_bodyid[j] == body and m.jnt_type[j] != J.mjJNT_FREE)
        body = m.body_parentid[body]
    return out


def _actuators_of(m: mujoco.MjModel, joints: set[int]) -> set[int]:
    return {a for a in range(m.nu) if m.actuator_trnid[a, 0] in joints}


def test_effectors_sites_and_chains_match_the_tree() -> None:
    m = fresh_model()
    c = ClimberModel(m)
    assert tuple(e.name for e in c.effectors) == EFFECTORS
    for e in c.effectors:
        side, part = e.name.split("_")
        assert m.site_bodyid[e.site] == m.body(e.name).id == e.body
        assert m.geom_bodyid[e.geom] == e.body
        parent = "torso" if part == "hand" else "pelvis"
        chain = _actuators_of(m, _path_joints(m, e.body, m.body(parent).id))
        assert set(e.chain.tolist()) == chain
        joints = {m.joint(int(m.actuator_trnid[a, 0])).name for a in chain}
        expected = ("shoulder", "elbow", "wrist") if part == "hand" else ("hip", "knee", "ankle")
        assert joints == {f"{side}_{j}" for j in expected}
        assert len(chain) == 5  # 3 (ball) + 1 + 1
        # The grip support's path spans every DOF between the root and the effector (spine for hands).
        assert set(e.support_path.tolist()) == _actuators_of(m, _path_joints(m, e.body, 0))
        eq = e.grip_eq
        assert m.eq_type[eq] == mujoco.mjtEq.mjEQ_CONNECT and m.eq_objtype[eq] == mujoco.mjtObj.mjOBJ_SITE
        assert m.eq_obj1id[eq] == e.site and m.eq_obj2id[eq] == e.grip_site
        assert m.site_bodyid[e.grip_site] == 0
        # Every gripping point of the effector (a hand: one; a foot: toe and heel) holds to a world site.
        eqs = grip_equalities(m, e.name)
        assert sorted(eqs) == sorted(e.grip_eqs) and len(eqs) == (1 if part == "hand" else 2)
        assert all(m.site_bodyid[m.eq_obj2id[i]] == 0 for i in eqs)


# Published active ranges of motion (AAOS, Greene & Heckman 1994; Soucie et al. 2011), degrees,
# widened by 10 deg where sources differ; positive = the named motion.
HUMAN_RANGE_DEG = {
    "elbow": (0.0, 160.0),  # flexion 0-150, no hyperextension
    "knee": (0.0, 160.0),  # flexion 0-150, no hyperextension
    "wrist": (-80.0, 90.0),  # extension 70, flexion 80
    "ankle": (-60.0, 30.0),  # plantarflexion 50, dorsiflexion 20-30
}
HUMAN_BALL_LIMIT_DEG = {"spine": 60.0, "neck": 90.0, "shoulder": 180.0, "hip": 140.0}


def test_joint_ranges_within_human_limits() -> None:
    m = fresh_model()
    for j in range(1, m.njnt):
        name = m.joint(j).name
        kind = name.split("_")[-1]
        lo, hi = np.degrees(m.jnt_range[j])
        assert m.jnt_limited[j], name
        if m.jnt_type[j] == J.mjJNT_HINGE:
            h_lo, h_hi = HUMAN_RANGE_DEG[kind]
            assert h_lo <= lo < hi <= h_hi, (name, lo, hi)
            assert hi - lo >= 60.0, name  # and wide enough to climb
        else:
            assert lo == 0.0 and 0.0 < hi <= HUMAN_BALL_LIMIT_DEG[kind], (name, hi)
    for kind in ("elbow", "knee"):
        assert np.degrees(m.jnt_range[m.joint(f"right_{kind}").id]).tolist() == pytest.approx([0.0, 150.0], abs=0.5)


@pytest.mark.parametrize("seed", range(3))
def test_set_pose_round_trips_through_mujoco_actuator_lengths(seed: int) -> None:
    """set_pose writes {dof: angle}; MuJoCo's actuator lengths (pose_angles) read the same angles back."""
    m = fresh_model()
    rng = np.random.default_rng(seed)
    angles = {h.name: float(rng.uniform(*np.radians(h.range_deg))) for h in HINGES}
    # Keep each ball joint's total rotation below pi, where the rotation vector is unique.
    for h in HINGES:
        if m.jnt_type[m.joint(h.joint).id] == J.mjJNT_BALL:
            angles[h.name] = float(np.clip(angles[h.name], -1.0, 1.0))
    qpos = random_qpos(m, rng)
    set_pose(m, qpos, angles)
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_fwdPosition(m, d)
    read = pose_angles(m, d)
    np.testing.assert_allclose([read[h.name] for h in HINGES], [angles[h.name] for h in HINGES], atol=1e-9)


def _site_after(m: mujoco.MjModel, site: str, angles: dict[str, float]) -> np.ndarray:
    d = mujoco.MjData(m)
    qpos = m.qpos0.copy()
    set_pose(m, qpos, angles)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(m, d)
    return d.site_xpos[m.site(site).id].copy()


@pytest.mark.parametrize("side", ["right", "left"])
def test_positive_angles_are_the_named_anatomical_motions(side: str) -> None:
    """From the standing pose (facing +x, left = +y), a positive angle moves the limb as anatomy says."""
    m = fresh_model()
    a = math.radians(30.0)
    s = 1.0 if side == "left" else -1.0
    hand0, foot0 = _site_after(m, f"{side}_hand", {}), _site_after(m, f"{side}_foot", {})
    checks = [
        (f"{side}_hand", f"{side}_shoulder_flex", np.array([1.0, 0.0, 0.0]), hand0),  # arm forward
        (f"{side}_hand", f"{side}_shoulder_abd", np.array([0.0, s, 0.0]), hand0),  # arm away from midline
        (f"{side}_hand", f"{side}_elbow_flex", np.array([1.0, 0.0, 0.0]), hand0),  # forearm forward
        (f"{side}_hand", f"{side}_wrist_flex", np.array([1.0, 0.0, 0.0]), hand0),  # palm side forward
        (f"{side}_foot", f"{side}_hip_flex", np.array([1.0, 0.0, 0.0]), foot0),  # thigh forward
        (f"{side}_foot", f"{side}_hip_abd", np.array([0.0, s, 0.0]), foot0),  # leg away from midline
        (f"{side}_foot", f"{side}_knee_flex", np.array([-1.0, 0.0, 0.0]), foot0),  # shank backward
        (f"{side}_foot", f"{side}_ankle_flex", np.array([0.0, 0.0, 1.0]), foot0),  # toes up
    ]
    for site, dof, direction, before in checks:
        moved = _site_after(m, site, {dof: a}) - before
        assert moved @ direction > 0.3 * np.linalg.norm(moved) > 0, (dof, moved)
    # Internal rotation of a forward-flexed elbow swings the forearm towards the midline.
    bent = {f"{side}_elbow_flex": math.radians(90.0)}
    moved = _site_after(m, f"{side}_hand", {**bent, f"{side}_shoulder_rot": a}) - _site_after(m, f"{side}_hand", bent)
    assert moved[1] * s < 0, moved
    # Spine flexion bends the torso forward, towards the wall.
    d = mujoco.MjData(m)
    head = m.body("head").id
    heads = []
    for angle in (0.0, a):
        qpos = m.qpos0.copy()
        set_pose(m, qpos, {"spine_flex": angle})
        d.qpos[:] = qpos
        mujoco.mj_kinematics(m, d)
        heads.append(d.xpos[head].copy())
    assert heads[1][0] > heads[0][0] + 0.1


def test_scene_contents() -> None:
    s = scene()
    m = s.model
    wall = m.geom("wall").id
    assert m.geom_type[wall] == mujoco.mjtGeom.mjGEOM_BOX
    np.testing.assert_allclose(m.geom_pos[wall][0] - m.geom_size[wall][0], 0.0, atol=1e-12)  # face at x = 0
    np.testing.assert_allclose(m.geom_pos[wall][2] + m.geom_size[wall][2], 10.0, atol=1e-9)  # 10 m high
    np.testing.assert_allclose(m.geom_pos[wall][2] - m.geom_size[wall][2], 0.0, atol=1e-9)  # from the floor
    assert m.geom_type[m.geom("floor").id] == mujoco.mjtGeom.mjGEOM_PLANE
    assert m.nlight >= 1
    cam = m.camera("track").id
    assert m.cam_mode[cam] == mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM
    assert m.cam_bodyid[cam] == m.body("pelvis").id
    np.testing.assert_allclose(m.key("start").qpos, s.start_qpos, atol=1e-5)  # MJCF text keeps 6 digits
    # Menagerie style: climber.xml has default classes used by its elements, scene.xml includes it.
    climber = ET.fromstring(s.climber_xml)
    classes = {d.get("class") for d in climber.iter("default")}
    assert {"climber", "collision", "visual"} <= classes
    body_geoms = [g for body in climber.iter("body") for g in body.findall("geom")]
    assert len(body_geoms) >= 15 and all(g.get("class") in ("collision", "visual") for g in body_geoms)
    actuators = [a for act in climber.iter("actuator") for a in act]
    assert len(actuators) == 26 and all(a.get("class") == "climber" for a in actuators)
    scene_root = ET.fromstring(s.scene_xml)
    assert [i.get("file") for i in scene_root.iter("include")] == ["climber.xml"]
    assert [k.get("name") for k in scene_root.iter("key")] == ["start"]
    assert {st.get("name") for st in climber.iter("site")} >= set(EFFECTORS)


def test_taller_wall() -> None:
    from wallclimb.model.mjcf import WallSpec

    m = build_scene(SceneSpec(wall=WallSpec(height_m=20.0))).model
    g = m.geom("wall").id
    np.testing.assert_allclose(m.geom_pos[g][2] + m.geom_size[g][2], 20.0, atol=1e-9)


def _step_written_scene(directory: Path, height_m: float, mass_kg: float, seconds: float = 0.5) -> None:
    """Write the scene, load it from disk, hold the start pose on the grips, step, fail on any warning."""
    spec = SceneSpec(body=BodyDimensions(height_m, mass_kg))
    built = build_scene(spec, gains=reference_scaled_gains(build_scene(spec).model))
    _, scene_file = built.write(directory)
    m = mujoco.MjModel.from_xml_path(str(scene_file))
    assert (m.nbody, m.njnt, m.nv, m.nu) == (16, 15, 32, 26)
    np.testing.assert_allclose(m.body_mass.sum(), mass_kg, rtol=1e-9)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    assert all(d.eq_active[m.equality(f"{e}_grip").id] for e in EFFECTORS)  # grips active from the keyframe
    mujoco.mj_forward(m, d)
    d.ctrl[:] = d.actuator_length  # PD holds the start pose
    grips = np.array([d.site_xpos[m.site(f"{e}_grip").id] for e in EFFECTORS])
    for _ in range(round(seconds / m.opt.timestep)):
        mujoco.mj_step(m, d)
    assert warnings_set(d) == {}
    assert np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
    sites = np.array([d.site_xpos[m.site(e).id] for e in EFFECTORS])
    np.testing.assert_allclose(sites, grips, atol=0.01)  # the grips held
    assert d.subtree_com[m.body("pelvis").id][2] > 0.3 * height_m  # and the body still hangs on them


@pytest.mark.parametrize(("height_m", "mass_kg"), SIZES)
def test_written_scene_loads_and_steps_without_warnings(tmp_path: Path, height_m: float, mass_kg: float) -> None:
    _step_written_scene(tmp_path, height_m, mass_kg)


def test_model_command_writes_files_that_load(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "model"
    assert main(["model", "--out", str(out), "--height-m", "1.6", "--mass-kg", "55"]) == 0
    assert "scene.xml" in capsys.readouterr().out
    m = mujoco.MjModel.from_xml_path(str(out / "scene.xml"))
    np.testing.assert_allclose(m.body_mass.sum(), 55.0, rtol=1e-9)
    # The exported actuators carry the PD gains: the shoulder has the reference kp 200, kd 20 of the
    # 1.75 m / 70 kg adult scaled by dynamic similarity, kp ~ m h and kd ~ m h^1.5.
    kp = 200.0 * (55.0 / 70.0) * (1.6 / 1.75)
    kd = 20.0 * (55.0 / 70.0) * (1.6 / 1.75) ** 1.5
    a = m.actuator("right_shoulder_flex").id
    # (the MJCF text carries 6 significant digits)
    np.testing.assert_allclose(m.actuator_gainprm[a, 0], kp, rtol=1e-5)
    np.testing.assert_allclose(m.actuator_biasprm[a, :3], [0.0, -kp, -kd], rtol=1e-5)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    mujoco.mj_forward(m, d)
    d.ctrl[:] = d.actuator_length
    mujoco.mj_step(m, d, nstep=200)
    assert warnings_set(d) == {}
    # A second run into the directory it created is allowed.
    assert main(["model", "--out", str(out)]) == 0
    assert mujoco.MjModel.from_xml_path(str(out / "climber.xml")).nu == 26


@pytest.mark.parametrize("args", [["--height-m", "2.5"], ["--mass-kg", "20"], ["--height-m", "tall"]])
def test_model_command_rejects_bad_sizes(tmp_path: Path, args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["model", "--out", str(tmp_path / "m"), *args])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err
    assert not (tmp_path / "m").exists()


def test_apply_gains_model_matches_export() -> None:
    """Gains set on a compiled model equal the gains written into the exported MJCF."""
    spec = SceneSpec()
    live = fresh_model()
    gains = reference_scaled_gains(live)
    apply_gains(live, gains)
    exported = build_scene(spec, gains=gains).model
    np.testing.assert_allclose(live.actuator_gainprm[:, 0], exported.actuator_gainprm[:, 0], rtol=1e-5)
    np.testing.assert_allclose(live.actuator_biasprm[:, :3], exported.actuator_biasprm[:, :3], rtol=1e-5)
