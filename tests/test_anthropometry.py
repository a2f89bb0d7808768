"""Anthropometry (paper Sec. III, Winter's table): masses, lengths and their scaling, measured in MuJoCo.

Independent truths: Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed. (2009),
Table 4.1 (segment mass / body mass) and Fig. 4.1 (segment lengths and landmark heights / body
height, after Drillis & Contini). The published fractions are restated here from the book; every
measured quantity comes from the compiled MuJoCo model (``body_mass``, ``xanchor``, geoms).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from _climber_helpers import SIZES, fresh_model
from wallclimb.errors import InvalidParameterError
from wallclimb.model.anthropometry import BodyDimensions

# Winter (2009) Table 4.1, segment mass / total body mass. Torso = thorax 0.216 + abdomen 0.139.
WINTER_MASS_FRACTION = {
    "hand": 0.006,
    "forearm": 0.016,
    "upper_arm": 0.028,
    "foot": 0.0145,
    "shank": 0.0465,
    "thigh": 0.100,
    "head": 0.081,
    "torso": 0.216 + 0.139,
    "pelvis": 0.142,
}

# Winter (2009) Fig. 4.1: lengths / height.
WINTER_LENGTH = {"upper_arm": 0.186, "forearm": 0.146, "thigh": 0.530 - 0.285, "shank": 0.285 - 0.039}
WINTER_HAND_LENGTH = 0.108
WINTER_FOOT_LENGTH = 0.152
# Winter (2009) Fig. 4.1: landmark heights above the floor / height, anatomical standing pose.
WINTER_HEIGHT = {"shoulder": 0.818, "hip": 0.530, "knee": 0.285, "ankle": 0.039}


def _anchor(model: mujoco.MjModel, data: mujoco.MjData, joint: str) -> np.ndarray:
    return data.xanchor[model.joint(joint).id].copy()


def _standing(height_m: float = 1.75, mass_kg: float = 70.0) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The figure in its reference configuration ``qpos0`` (anatomical pose, all joint angles 0)."""
    model = fresh_model(height_m, mass_kg)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


def _sole_z(model: mujoco.MjModel, data: mujoco.MjData, side: str) -> float:
    """Lowest point of the foot capsule (the floor under the standing figure)."""
    g = model.geom(f"{side}_foot").id
    return float(data.geom_xpos[g][2] - model.geom_size[g][0])


@pytest.mark.parametrize(("height_m", "mass_kg"), SIZES)
def test_masses_sum_to_body_mass(height_m: float, mass_kg: float) -> None:
    model = fresh_model(height_m, mass_kg)
    np.testing.assert_allclose(model.body_mass[1:].sum(), mass_kg, rtol=1e-9)
    np.testing.assert_allclose(model.body_subtreemass[model.body("pelvis").id], mass_kg, rtol=1e-9)
    assert model.body_mass[0] == 0.0


@pytest.mark.parametrize("mass_kg", [40.0, 70.0, 130.0])
def test_segment_masses_follow_winter_table(mass_kg: float) -> None:
    model = fresh_model(1.75, mass_kg)
    for part, fraction in WINTER_MASS_FRACTION.items():
        names = [part] if part in ("head", "torso", "pelvis") else [f"right_{part}", f"left_{part}"]
        for name in names:
            np.testing.assert_allclose(
                model.body_mass[model.body(name).id] / mass_kg, fraction, rtol=1e-6, err_msg=name
            )


@pytest.mark.parametrize("height_m", [1.4, 1.75, 2.1])
def test_segment_lengths_follow_winter_proportions(height_m: float) -> None:
    model, data = _standing(height_m)
    for side in ("right", "left"):
        pairs = {
            "upper_arm": ("shoulder", "elbow"),
            "forearm": ("elbow", "wrist"),
            "thigh": ("hip", "knee"),
            "shank": ("knee", "ankle"),
        }
        for part, (a, b) in pairs.items():
            length = np.linalg.norm(_anchor(model, data, f"{side}_{b}") - _anchor(model, data, f"{side}_{a}"))
            np.testing.assert_allclose(length / height_m, WINTER_LENGTH[part], rtol=1e-4, err_msg=f"{side} {part}")
        # Hand: wrist to the far end of the hand capsule; foot: heel to toe of the foot capsule.
        g = model.geom(f"{side}_hand").id
        wrist = _anchor(model, data, f"{side}_wrist")
        axis = data.geom_xmat[g].reshape(3, 3)[:, 2] * model.geom_size[g][1]
        ends = (data.geom_xpos[g] + axis, data.geom_xpos[g] - axis)
        hand = max(np.linalg.norm(p - wrist) for p in ends) + model.geom_size[g][0]
        np.testing.assert_allclose(hand / height_m, WINTER_HAND_LENGTH, rtol=1e-3, err_msg=f"{side} hand")
        g = model.geom(f"{side}_foot").id
        foot = 2 * model.geom_size[g][1] + 2 * model.geom_size[g][0]  # capsule extent: cylinder + two caps
        np.testing.assert_allclose(foot / height_m, WINTER_FOOT_LENGTH, rtol=1e-4, err_msg=f"{side} foot")


@pytest.mark.parametrize("height_m", [1.4, 1.75, 2.1])
def test_landmark_heights_follow_winter_proportions(height_m: float) -> None:
    model, data = _standing(height_m)
    floor = _sole_z(model, data, "right")
    np.testing.assert_allclose(_sole_z(model, data, "left"), floor, atol=1e-12)
    for landmark, fraction in WINTER_HEIGHT.items():
        for side in ("right", "left"):
            z = _anchor(model, data, f"{side}_{landmark}")[2] - floor
            np.testing.assert_allclose(z / height_m, fraction, rtol=1e-4, err_msg=f"{side} {landmark}")
    head = model.geom("head").id
    top = data.geom_xpos[head][2] + model.geom_size[head][0] - floor
    assert 0.9 * height_m < top <= height_m + 1e-9  # the head's sphere stays inside the standing height


def test_lengths_scale_with_height_and_masses_do_not() -> None:
    short, tall = fresh_model(1.4, 70.0), fresh_model(2.1, 70.0)
    ratio = 2.1 / 1.4
    climber = [b for b in range(1, short.nbody)]
    np.testing.assert_allclose(tall.body_pos[climber], ratio * short.body_pos[climber], rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(tall.body_ipos[climber], ratio * short.body_ipos[climber], rtol=1e-5, atol=1e-9)
    geoms = [g for g in range(short.ngeom) if short.geom_bodyid[g] > 0]
    np.testing.assert_allclose(tall.geom_size[geoms], ratio * short.geom_size[geoms], rtol=1e-5, atol=1e-9)
    np.testing.assert_allclose(tall.body_mass, short.body_mass, rtol=1e-12)
    np.testing.assert_allclose(tall.body_inertia[climber], ratio**2 * short.body_inertia[climber], rtol=1e-4)


def test_masses_scale_with_mass_and_lengths_do_not() -> None:
    light, heavy = fresh_model(1.75, 40.0), fresh_model(1.75, 130.0)
    climber = list(range(1, light.nbody))
    np.testing.assert_allclose(heavy.body_mass[climber], 130.0 / 40.0 * light.body_mass[climber], rtol=1e-5)
    np.testing.assert_allclose(heavy.body_inertia[climber], 130.0 / 40.0 * light.body_inertia[climber], rtol=1e-4)
    np.testing.assert_allclose(heavy.body_pos, light.body_pos, atol=1e-12)


def test_inertias_are_physical() -> None:
    """Positive principal moments that satisfy the triangle inequality (a real rigid body)."""
    model = fresh_model()
    for b in range(1, model.nbody):
        i = np.sort(model.body_inertia[b])
        assert i[0] > 0
        assert i[0] + i[1] >= i[2] * (1 - 1e-9), model.body(b).name


@pytest.mark.parametrize(("height_m", "mass_kg"), [(1.4, 40.0), (2.1, 130.0), (1.4, 130.0), (2.1, 40.0), (1.75, 70)])
def test_accepted_range_includes_its_ends(height_m: float, mass_kg: float) -> None:
    dims = BodyDimensions(height_m, mass_kg)
    assert (dims.height_m, dims.mass_kg) == (height_m, mass_kg)


@pytest.mark.parametrize(
    ("height_m", "mass_kg"),
    [
        (1.39, 70.0),
        (2.11, 70.0),
        (1.75, 39.9),
        (1.75, 130.1),
        (0.0, 70.0),
        (-1.75, 70.0),
        (math.nan, 70.0),
        (1.75, math.inf),
        ("1.75", 70.0),
        (None, 70.0),
    ],
)
def test_invalid_sizes_raise(height_m: object, mass_kg: object) -> None:
    with pytest.raises(InvalidParameterError):
        BodyDimensions(height_m, mass_kg)  # type: ignore[arg-type]
    assert issubclass(InvalidParameterError, ValueError)
