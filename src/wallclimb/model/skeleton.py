"""The climber's kinematic tree: 15 body parts, 14 joints, 26 joint degrees of freedom (paper Sec. III, Fig. 2).

Degree-of-freedom allocation (sums to 26):

=============  ====  ==========================================
joint          DOF   hinge names (``<joint>_<motion>``)
=============  ====  ==========================================
spine          3     flex, bend, twist   (pelvis -> torso)
neck           3     flex, bend, twist   (torso -> head)
shoulders      3+3   flex, abd, rot      (torso -> upper arm)
elbows         1+1   flex                (upper arm -> forearm)
wrists         1+1   flex                (forearm -> hand)
hips           3+3   flex, abd, rot      (pelvis -> thigh)
knees          1+1   flex                (thigh -> shank)
ankles         1+1   flex (dorsiflexion) (shank -> foot)
=============  ====  ==========================================

A 3-DOF joint is one MuJoCo ``ball`` joint (so the model has exactly 14 joints besides the root);
its three DOFs are the components of the joint's rotation vector (axis times angle, the exponential
coordinates that MuJoCo reports as the ``actuator_length`` of a ball-joint actuator) along three
anatomical axes. Each DOF has its own actuator, PD gains, strength and target range; the ball's
hard limit is a cone (:data:`BALL_LIMIT_DEG`). A 1-DOF joint is a ``hinge``. Positive angles are the
anatomical motion named: flexion (forward), abduction (away from the midline), internal rotation;
knee flexion bends the shank back, ankle flexion is dorsiflexion (toes up).

Joint strength (the torque limit of each DOF, N m, for the 1.75 m / 70 kg reference adult) follows
the peak isometric torques of young adults reported by Anderson, Madigan & Nussbaum, "Maximum
voluntary joint torque as a function of joint angle and angular velocity", J. Biomech. 40 (2007)
(hip, knee, ankle), Kulig, Andrews & Hay, "Human strength curves", Exerc. Sport Sci. Rev. 12 (1984)
(shoulder, elbow, wrist) and Chaffin, Andersson & Martin, *Occupational Biomechanics*, 4th ed. (2006)
(trunk, neck), rounded. Limits scale with body mass times height (joint moments normalised by
:math:`m g h`, Hof, "Scaling gait data to body size", Gait & Posture 4 (1996)).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Side = Literal["right", "left"]
SIDES: tuple[Side, Side] = ("right", "left")

EFFECTORS: tuple[str, str, str, str] = ("right_hand", "left_hand", "right_foot", "left_foot")
"""End effectors in the paper's words, in a fixed order used by every per-effector array."""


BALL_LIMIT_DEG: dict[str, float] = {"spine": 45.0, "neck": 70.0, "shoulder": 175.0, "hip": 125.0}
"""Cone limit (largest total rotation from the reference pose) of each ball joint, degrees."""


@dataclass(frozen=True)
class Hinge:
    """One actuated joint degree of freedom (a hinge, or one axis of a ball joint)."""

    name: str
    """Unique DOF name, also its actuator's name, e.g. ``"right_shoulder_flex"``."""
    joint: str
    """The anatomical joint it belongs to, e.g. ``"right_shoulder"``."""
    body: str
    """The child body it moves."""
    axis: tuple[float, float, float]
    """Axis in the child body's frame; a positive angle is the named anatomical motion."""
    range_deg: tuple[float, float]
    """Human range of motion, degrees (a hinge's limit; for a ball DOF, the range of its targets)."""
    strength_nm: float
    """Torque limit for the reference adult, N m (see module docstring)."""


def _sided(side: Side, right: tuple[float, float, float]) -> tuple[float, float, float]:
    """Mirror an abduction / rotation axis for the left side."""
    if side == "right":
        return right
    return (-right[0], -right[1], -right[2])


def _hinges() -> tuple[Hinge, ...]:
    flex = (0.0, -1.0, 0.0)  # forward flexion of a segment hanging down (or pointing forward)
    hinges: list[Hinge] = [
        Hinge("spine_flex", "spine", "torso", (0.0, 1.0, 0.0), (-30, 60), 200.0),
        Hinge("spine_bend", "spine", "torso", (1.0, 0.0, 0.0), (-30, 30), 150.0),
        Hinge("spine_twist", "spine", "torso", (0.0, 0.0, 1.0), (-40, 40), 80.0),
        Hinge("neck_flex", "neck", "head", (0.0, 1.0, 0.0), (-50, 60), 30.0),
        Hinge("neck_bend", "neck", "head", (1.0, 0.0, 0.0), (-40, 40), 30.0),
        Hinge("neck_twist", "neck", "head", (0.0, 0.0, 1.0), (-70, 70), 20.0),
    ]
    for side in SIDES:
        hinges += [
            Hinge(f"{side}_shoulder_flex", f"{side}_shoulder", f"{side}_upper_arm", flex, (-50, 180), 100.0),
            Hinge(
                f"{side}_shoulder_abd",
                f"{side}_shoulder",
                f"{side}_upper_arm",
                _sided(side, (-1.0, 0.0, 0.0)),
                (-30, 170),
                90.0,
            ),
            Hinge(
                f"{side}_shoulder_rot",
                f"{side}_shoulder",
                f"{side}_upper_arm",
                _sided(side, (0.0, 0.0, 1.0)),
                (-90, 90),
                50.0,
            ),
            Hinge(f"{side}_elbow_flex", f"{side}_elbow", f"{side}_forearm", flex, (0, 150), 80.0),
            Hinge(f"{side}_wrist_flex", f"{side}_wrist", f"{side}_hand", flex, (-70, 80), 20.0),
        ]
    for side in SIDES:
        hinges += [
            Hinge(f"{side}_hip_flex", f"{side}_hip", f"{side}_thigh", flex, (-20, 130), 200.0),
            Hinge(
                f"{side}_hip_abd",
                f"{side}_hip",
                f"{side}_thigh",
                _sided(side, (-1.0, 0.0, 0.0)),
                (-30, 50),
                150.0,
            ),
            Hinge(
                f"{side}_hip_rot",
                f"{side}_hip",
                f"{side}_thigh",
                _sided(side, (0.0, 0.0, 1.0)),
                (-45, 45),
                80.0,
            ),
            Hinge(f"{side}_knee_flex", f"{side}_knee", f"{side}_shank", (0.0, 1.0, 0.0), (0, 150), 220.0),
            Hinge(f"{side}_ankle_flex", f"{side}_ankle", f"{side}_foot", flex, (-50, 30), 150.0),
        ]
    return tuple(hinges)


HINGES: tuple[Hinge, ...] = _hinges()
"""All 26 actuated DOFs, in actuator order."""

BALL_JOINTS: frozenset[str] = frozenset(
    j for j in dict.fromkeys(h.joint for h in HINGES) if sum(h.joint == j for h in HINGES) == 3
)
"""Anatomical joints modelled as MuJoCo ball joints (spine, neck, shoulders, hips)."""


def joint_type(joint: str) -> str:
    """``"ball"`` or ``"hinge"``."""
    return "ball" if joint in BALL_JOINTS else "hinge"


def ball_limit_deg(joint: str) -> float:
    """Cone limit of a ball joint, degrees."""
    return BALL_LIMIT_DEG[joint.split("_")[-1]]


BODIES: tuple[str, ...] = (
    "pelvis",
    "torso",
    "head",
    "right_upper_arm",
    "right_forearm",
    "right_hand",
    "left_upper_arm",
    "left_forearm",
    "left_hand",
    "right_thigh",
    "right_shank",
    "right_foot",
    "left_thigh",
    "left_shank",
    "left_foot",
)
"""The 15 body parts; ``pelvis`` carries the free root joint."""

ANATOMICAL_JOINTS: tuple[str, ...] = tuple(dict.fromkeys(h.joint for h in HINGES))
"""The 14 joints of the paper's figure (a 3-DOF joint counts once)."""


def limb_chain(effector: str) -> tuple[str, ...]:
    """DOF names of an effector's limb chain (paper Fig. 3): shoulder-elbow-wrist or hip-knee-ankle.

    The same hinges form its Jacobian-transpose chain (Fig. 8): the virtual forces of the
    touch-wall control and of gravity compensation act through exactly these joints.
    """
    side, part = effector.split("_")
    joints = ("shoulder", "elbow", "wrist") if part == "hand" else ("hip", "knee", "ankle")
    names = {f"{side}_{j}" for j in joints}
    return tuple(h.name for h in HINGES if h.joint in names)


def limb_root_parent(effector: str) -> str:
    """The body a limb chain hangs from: ``torso`` for arms, ``pelvis`` for legs."""
    return "torso" if effector.endswith("hand") else "pelvis"


def limb_bodies(effector: str) -> tuple[str, ...]:
    """Bodies moved by the limb chain, proximal first."""
    side, part = effector.split("_")
    parts = ("upper_arm", "forearm", "hand") if part == "hand" else ("thigh", "shank", "foot")
    return tuple(f"{side}_{p}" for p in parts)
