"""The visual figure: shapes that only show, on the unchanged collision capsules and inertias."""

from __future__ import annotations

import mujoco
import numpy as np

from _climber_helpers import fresh_model, keyframe_data
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.builder import CLIMBER_FILE, SceneSpec, build_scene
from wallclimb.model.figure import COLLISION_GROUP, VISUAL_GROUP
from wallclimb.model.skeleton import BODIES


def test_visual_geoms_neither_collide_nor_weigh() -> None:
    m = fresh_model()
    body_ids = {m.body(b).id for b in BODIES}
    visual = [g for g in range(m.ngeom) if m.geom_group[g] == VISUAL_GROUP]
    assert {int(m.geom_bodyid[g]) for g in visual} == body_ids  # every body part is shaped
    for g in visual:
        assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0
    for g in range(m.ngeom):
        if m.geom_bodyid[g] in body_ids and m.geom_contype[g]:
            assert m.geom_group[g] == COLLISION_GROUP, m.geom(g).name
    dims = BodyDimensions()
    for b in BODIES:  # masses and inertias are the anthropometric table's, not the shapes'
        seg = dims.segment(b.removeprefix("right_").removeprefix("left_"))
        np.testing.assert_allclose(m.body_mass[m.body(b).id], seg.mass_kg, rtol=1e-6)
        np.testing.assert_allclose(sorted(m.body_inertia[m.body(b).id]), sorted(seg.inertia_kg_m2), rtol=1e-5)


def test_visual_geoms_do_not_change_the_physics() -> None:
    """Without the visual geoms MuJoCo steps the gripped, falling body bit for bit the same."""
    s = build_scene(SceneSpec(body=BodyDimensions(1.6, 60.0)))
    stripped = "\n".join(line for line in s.climber_xml.split("\n") if 'class="visual" type=' not in line)
    models = [
        mujoco.MjModel.from_xml_string(s.scene_xml, assets={CLIMBER_FILE: xml.encode()})
        for xml in (s.climber_xml, stripped)
    ]
    assert models[0].ngeom > models[1].ngeom + 30
    runs = []
    for m in models:
        d = keyframe_data(m)
        d.eq_active[m.equality("right_hand_grip").id] = 1
        d.ctrl[:] = 0.0
        contacts = 0
        for _ in range(400):  # hangs limp from one hand, swinging against the wall
            mujoco.mj_step(m, d)
            contacts += d.ncon
        assert contacts > 0
        runs.append((d.qpos.copy(), d.qvel.copy()))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_figure_fits_the_body_height() -> None:
    """The shapes span the figure's height: from the soles to the top of the head, within 3 %."""
    for height in (1.55, 1.95):
        s = build_scene(SceneSpec(body=BodyDimensions(height, 70.0)))
        m = s.model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)  # qpos0: the reference standing pose
        lo, hi = np.inf, -np.inf
        for g in range(m.ngeom):
            if m.geom_group[g] != VISUAL_GROUP:
                continue
            aabb = m.geom_aabb[g]  # local box centre and half sizes
            R = d.geom_xmat[g].reshape(3, 3)
            centre = d.geom_xpos[g] + R @ aabb[:3]
            half = np.abs(R) @ aabb[3:]
            lo, hi = min(lo, centre[2] - half[2]), max(hi, centre[2] + half[2])
        assert abs((hi - lo) - height) < 0.03 * height, (height, lo, hi)
