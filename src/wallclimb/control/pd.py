"""PD control (paper Sec. V-A, Eq. 1) with the paper's reference-scaled gains (Sec. VI).

.. math:: \\tau = k_p (q_d - q) + k_d (\\dot q_d - \\dot q), \\qquad \\dot q_d = 0

The shoulder is the reference joint with :math:`k_p = 200`, :math:`k_d = 20` (for the 1.75 m /
70 kg reference adult; other sizes scale them by dynamic similarity, see
:func:`size_scaled_reference_gains`); every other DOF's gains are those times the ratio of its
*joint mass* to the shoulder's. A joint's mass is the mass it moves:
its child body's subtree mass (MuJoCo's ``body_subtreemass``), e.g. upper arm + forearm + hand for a
shoulder. The three DOFs of a ball joint share its gains.

Eq. 1 runs inside every physics step: each DOF has a MuJoCo ``general`` actuator with gain
:math:`k_p` and affine bias :math:`(0, -k_p, -k_d)`, so its force is :math:`k_p(u - q) - k_d \\dot q`
clamped to the joint's strength. A feed-forward torque :math:`\\tau_{ff}` (gravity compensation,
Jacobian-transpose forces) enters through the control, :math:`u = q_d + \\tau_{ff} / k_p`, so that
the strength limit bounds the *total* joint torque.

Bounded-effort PD (not in the paper, see docs/paper-map.md): a DOF may be given a *spring bound*
:math:`\\alpha_i`, a fraction of its strength :math:`\\bar\\tau_i`; its position error is then clipped so
that the spring part of Eq. 1 never asks more than that,

.. math:: \\tau_i = \\tau_{ff,i} + k_{p,i}\\, \\mathrm{clip}\\big(e_i, \\pm \\alpha_i \\bar\\tau_i / k_{p,i}\\big)
          - k_{d,i} \\dot q_i

A target pose the closed chain of the grips cannot reach (the hip rotation of a leg whose foot is
held at toe and heel) is then pursued with a bounded effort instead of the full strength.

Bounded damping (effort shaping, free wall): a DOF may also be given a *damping bound* :math:`\\beta_i`; the
damping part is then clipped, :math:`-\\mathrm{clip}(k_{d,i} \\dot q_i, \\pm \\beta_i \\bar\\tau_i)`. MuJoCo's
actuator computes :math:`-k_d \\dot q` itself, so the control carries the excess back,
:math:`u \\mathrel{+}= (k_d \\dot q - \\mathrm{clip}(k_d \\dot q, \\pm \\beta \\bar\\tau)) / k_p`, with the velocity of
the tick. The velocity is taken from ``qvel`` (:func:`actuator_velocity_map`), not from
``actuator_velocity``, which after ``mj_step`` still holds the step's start; with one physics step per
control tick (the default rates) the carried excess is then exact for the actuator's explicit force.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np

from wallclimb.model.anthropometry import DEFAULT_HEIGHT_M, DEFAULT_MASS_KG, BodyDimensions
from wallclimb.model.climber import ClimberModel
from wallclimb.model.skeleton import HINGES

PoseTarget = tuple[np.ndarray, np.ndarray, list[int], list[np.ndarray]]
"""(actuators, hinge angles, ball indices, ball quaternions) from :meth:`PdTargets.pose`."""

REFERENCE_KP = 200.0
"""Shoulder proportional gain, N m / rad."""
REFERENCE_KD = 20.0
"""Shoulder derivative gain, N m s / rad."""
REFERENCE_JOINT = "right_shoulder"

SPRING_BOUNDS: dict[str, float] = {f"{side}_hip_{m}": 0.5 for side in ("right", "left") for m in ("abd", "rot")}
"""The climbing controller's spring bounds :math:`\\alpha_i` (fraction of strength): the hips'
abduction and rotation, whose targets the feet's grips most often contradict (a holding leg's foot
is fixed at toe and heel, so its hip rotation follows the pelvis). Bounding the trunk too lowered
its effort further but let the torso yaw / roll past 45 degrees in some three-limb runs
(docs/results.md). Every other DOF is unbounded (its spring may use the full strength)."""


HOLDING_SPRING_BOUNDS: dict[str, float] = {
    f"{side}_{dof}": 0.6
    for side in ("right", "left")
    for dof in ("shoulder_flex", "shoulder_abd", "shoulder_rot", "elbow_flex", "wrist_flex")
}
"""Compliant Holding (effort shaping): spring bounds :math:`\\alpha_i` of an arm's DOFs while its hand holds
(Fixed or Moving) and at least one other effector holds too. Two grips close a loop through the body,
so the holding pose the PD tracks is in general unreachable (the body moved since the pose was taken
or set) and its unbounded spring pushes against the grip with the joint's full strength; a hand that
holds alone is an open chain and keeps its full spring. 0.6 was chosen on the strategy matrix
(0.5 and 0.7 measured, docs/effort.md). Applied by :class:`~wallclimb.control.effort_shaping.EffortShaping`
(owned by the controller) through :meth:`PdTargets.bound_springs`."""


TWO_GRIP_TRUNK_BOUNDS: dict[str, float] = {"spine_flex": 0.4, "spine_bend": 0.4, "spine_twist": 0.4}
"""Compliant trunk (effort shaping): spring bounds of the spine while exactly two effectors grip. The spine's
mass-scaled gains reach its strength at 2-5 degrees of error; with two grips (a diagonal, or both
hands) the whole load passes through the trunk and the grip support's feed-forward alone asks
0.75-0.95 of the side bend's strength during the first 0.3 s of a swing (measured in crosswise),
so the spring's pull back to the upright target drove it to the limit. With one grip the trunk is
an open chain that must hold the posture; bounding it with three or four grips too made
three-to-one slower and let it roll further (docs/effort.md)."""


TWO_GRIP_TRUNK_DAMPING_BOUNDS: dict[str, float] = {"spine_flex": 0.2, "neck_flex": 0.2}
"""Hanging trunk's damping (effort shaping): damping bounds :math:`\\beta_i` of the spine's
and the neck's flexion while the body hangs on both hands with both feet in Swinging. In frog the
spine's flexion was at its strength 3.7-4.0 % of the run, 95 % of those ticks on damping, and the
neck's 1.1-1.3 %, while the legs swing up (docs/effort.md, which also has the values and patterns
measured and not kept)."""


def check_spring_bounds(bounds: Mapping[str, float]) -> None:
    """Raise ``ValueError`` unless ``bounds`` maps DOF names to fractions in (0, 1]."""
    unknown = sorted(set(bounds) - {h.name for h in HINGES})
    if unknown or any(not (0.0 < v <= 1.0) for v in bounds.values()):
        raise ValueError(f"spring bounds must name DOFs and lie in (0, 1]: {dict(bounds)}")


def actuator_velocity_map(model: mujoco.MjModel) -> np.ndarray:
    """``(nu, nv)`` matrix :math:`G` with :math:`\\dot L = G \\dot q` for joint-transmission actuators.

    A hinge actuator's row is its gear on the joint's DOF, a ball joint's its 3-vector gear on the
    joint's three DOFs (MuJoCo's ``actuator_moment`` of a joint transmission, constant).
    """
    out = np.zeros((model.nu, model.nv))
    for i in range(model.nu):
        if model.actuator_trntype[i] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ValueError(f"actuator {model.actuator(i).name!r} is not a joint transmission")
        j = model.actuator_trnid[i, 0]
        dof = model.jnt_dofadr[j]
        n = 3 if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL else 1
        out[i, dof : dof + n] = model.actuator_gear[i, :n]
    return out


def joint_masses_kg(model: mujoco.MjModel) -> dict[str, float]:
    """Mass moved by each DOF (its child body's subtree mass), keyed by DOF name."""
    out = {}
    for h in HINGES:
        body = model.jnt_bodyid[model.joint(h.joint).id]
        out[h.name] = float(model.body_subtreemass[body])
    return out


def size_scaled_reference_gains(body: BodyDimensions) -> tuple[float, float]:
    """The shoulder's (kp, kd) for a climber of another size than the 1.75 m / 70 kg reference.

    Dynamic similarity under gravity: torques scale with :math:`m g h` and times with
    :math:`\\sqrt{h / g}`, so :math:`k_p \\propto m h` and :math:`k_d \\propto m h^{3/2}` (the same
    :math:`m h` scaling as the strength table). The reference adult gets exactly 200 and 20.
    """
    m = body.mass_kg / DEFAULT_MASS_KG
    h = body.height_m / DEFAULT_HEIGHT_M
    return REFERENCE_KP * m * h, REFERENCE_KD * m * h**1.5


def reference_scaled_gains(
    model: mujoco.MjModel, kp_ref: float = REFERENCE_KP, kd_ref: float = REFERENCE_KD
) -> dict[str, tuple[float, float]]:
    """``{dof: (kp, kd)}``: the reference gains times joint mass / shoulder mass."""
    masses = joint_masses_kg(model)
    ref = masses[f"{REFERENCE_JOINT}_flex"]
    return {name: (kp_ref * m / ref, kd_ref * m / ref) for name, m in masses.items()}


def apply_gains(model: mujoco.MjModel, gains: dict[str, tuple[float, float]]) -> None:
    """Write PD gains into the compiled model's actuators (gain and affine bias)."""
    for name, (kp, kd) in gains.items():
        a = model.actuator(name).id
        model.actuator_gainprm[a, 0] = kp
        model.actuator_biasprm[a, 0:3] = (0.0, -kp, -kd)


class PdTargets:
    """PD targets of every DOF, and the actuator controls that track them.

    A hinge's target is an angle. A ball joint's target is an orientation :math:`q_d`; its three
    actuators get the geodesic error :math:`e = \\log(q^{-1} q_d)` (child frame, ``mju_subQuat``)
    projected on their gear axes, :math:`u_k = L_k + g_k \\cdot e`, so the actuator force
    :math:`k_p (u_k - L_k) - k_d \\omega_k = k_p\\, g_k \\cdot e - k_d\\, \\omega_k` is a proper rotational PD
    about the error axis even at large angles, where the rotation-vector components :math:`L_k`
    that MuJoCo reports are far from independent angles. Feed-forward torques enter as
    :math:`u \\mathrel{+}= \\tau_{ff} / k_p`.
    """

    def __init__(
        self, climber: ClimberModel, data: mujoco.MjData, spring_bounds: Mapping[str, float] | None = None
    ) -> None:
        m = climber.model
        self.kp = m.actuator_gainprm[:, 0].copy()
        if np.any(self.kp <= 0):
            raise ValueError("every actuator needs kp > 0 (call apply_gains first)")
        self._inv_kp = 1.0 / self.kp
        bounds = dict(spring_bounds or {})
        check_spring_bounds(bounds)
        fraction = np.array([bounds.get(h.name, np.inf) for h in HINGES])
        self.spring_max = fraction * m.actuator_forcerange[:, 1] * self._inv_kp
        """Largest position error :math:`\\alpha_i \\bar\\tau_i / k_{p,i}` of each DOF's spring (inf: unbounded)."""
        self._spring_max_base = self.spring_max.copy()
        self._limit_over_kp = m.actuator_forcerange[:, 1] * self._inv_kp
        self._limit = m.actuator_forcerange[:, 1].copy()
        self._kd = -m.actuator_biasprm[:, 2].copy()
        self.velocity_map = actuator_velocity_map(m)
        """(nu, nv): actuator velocities from ``qvel`` (joint transmissions: each row its gear on the joint's DOFs)."""
        self._qvel = data.qvel  # live view
        self.damping_max = np.full(climber.nu, np.inf)
        """Largest damping torque :math:`\\beta_i \\bar\\tau_i` of each DOF, N m (inf: unbounded)."""
        self.angle = np.zeros(climber.nu)
        """Hinge targets, rad (entries of ball-joint actuators are unused)."""
        balls = climber.ball_joints
        self.quat = np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (len(balls), 1))
        """Ball-joint target orientations (w, x, y, z), relative to the parent body."""
        self._ball_qadr = [b.qposadr for b in balls]
        self._ball_qpos = [data.qpos[b.qposadr : b.qposadr + 4] for b in balls]
        self._ball_acts = np.concatenate([b.actuators for b in balls])
        # (nu, 3 * balls): the gear rows of each ball joint placed at its actuators' rows.
        self._ball_matrix = np.zeros((climber.nu, 3 * len(balls)))
        for k, b in enumerate(balls):
            self._ball_matrix[b.actuators, 3 * k : 3 * k + 3] = b.gear
        self._err = np.zeros((len(balls), 3))
        self._length = data.actuator_length  # live view
        self._follow = np.zeros(climber.nu, dtype=bool)
        self._angle_mask = np.zeros(climber.nu)
        self.angle_mask = self._angle_mask
        """1 for the hinge actuators that track :attr:`angle`."""
        self.ball_active = np.zeros(len(balls), dtype=np.uint8)
        """1 for the ball joints that track :attr:`quat` (0: damping only)."""
        self._balls_active: list[int] = []
        self._ball_index = {int(a): k for k, b in enumerate(balls) for a in b.actuators}
        self._is_ball = np.zeros(climber.nu, dtype=bool)
        self._is_ball[self._ball_acts] = True
        self.follow(np.zeros(0, dtype=int), False)

    def bound_springs(self, actuators: np.ndarray, fractions: np.ndarray) -> None:
        """Bound the springs of ``actuators`` at ``fractions`` of their strength (their own bound if lower).

        :math:`e_{max,i} = \\min(e_{max,i}^0, \\alpha_i \\bar\\tau_i / k_{p,i})`, with :math:`e^0_{max}` the
        constructor's bounds (``inf`` where ``fractions`` is ``inf``).

        Written in place into :attr:`spring_max` (the C hot path reads the same array);
        :meth:`unbound_springs` gives the constructor's bounds back.
        """
        base = self._spring_max_base[actuators]
        self.spring_max[actuators] = np.minimum(base, fractions * self._limit_over_kp[actuators])

    def unbound_springs(self, actuators: np.ndarray) -> None:
        """The constructor's spring bounds for ``actuators`` again (see :meth:`bound_springs`)."""
        self.spring_max[actuators] = self._spring_max_base[actuators]

    def bound_damping(self, actuators: np.ndarray, fractions: np.ndarray) -> None:
        """Bound the damping torque of ``actuators`` at ``fractions`` of their strength (in place, like springs)."""
        self.damping_max[actuators] = fractions * self._limit[actuators]

    def unbound_damping(self, actuators: np.ndarray) -> None:
        """Unbounded damping for ``actuators`` again (see :meth:`bound_damping`)."""
        self.damping_max[actuators] = np.inf

    def balls_of(self, actuators: np.ndarray) -> list[int]:
        """Indices of the ball joints driven by any of ``actuators``."""
        return sorted({self._ball_index[int(a)] for a in actuators if int(a) in self._ball_index})

    def capture(self, actuators: np.ndarray) -> None:
        """Hold the current pose of the joints of ``actuators`` (and stop following, see :meth:`follow`)."""
        self.follow(actuators, False)
        self.angle[actuators] = self._length[actuators]
        for k in self.balls_of(actuators):
            self.quat[k] = self._ball_qpos[k]

    def follow(self, actuators: np.ndarray, on: bool) -> None:
        """Damping only for ``actuators``: their target follows the current pose (Reached / Gave-Up)."""
        self._follow[actuators] = on
        self._balls_active = [k for k in range(len(self._ball_qpos)) if not self._follow[self._ball_acts[3 * k]]]
        self.ball_active[:] = 0
        self.ball_active[self._balls_active] = 1
        for k in range(len(self._ball_qpos)):
            if self._follow[self._ball_acts[3 * k]]:
                self._err[k] = 0.0
        hinge_follow = self._follow & ~self._is_ball
        self._angle_mask[:] = (~(self._is_ball | hinge_follow)).astype(float)

    def pose(self, model: mujoco.MjModel, actuators: np.ndarray, angles_rad: Mapping[str, float]) -> PoseTarget:
        """Precomputed targets of ``actuators`` for a pose ``{dof name: rad}`` (for :meth:`apply`)."""
        from wallclimb.model.pose import set_pose

        qpos = model.qpos0.copy()
        set_pose(model, qpos, angles_rad)
        angles = np.array([angles_rad.get(model.actuator(int(a)).name, 0.0) for a in actuators])
        balls = self.balls_of(actuators)
        quats = [qpos[self._ball_qadr[k] : self._ball_qadr[k] + 4].copy() for k in balls]
        return actuators, angles, balls, quats

    def apply(self, target: PoseTarget) -> None:
        """Set the targets returned by :meth:`pose` (and stop following)."""
        actuators, angles, balls, quats = target
        self.follow(actuators, False)
        self.angle[actuators] = angles
        for k, q in zip(balls, quats, strict=True):
            self.quat[k] = q
