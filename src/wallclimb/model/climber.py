"""Named access to the compiled climber: ids and index arrays, computed once, kept apart from control.

Every per-effector array is in :data:`~wallclimb.model.skeleton.EFFECTORS` order; every per-DOF
array is in actuator order (:data:`~wallclimb.model.skeleton.HINGES`).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from wallclimb.model.mjcf import grip_pairs
from wallclimb.model.skeleton import EFFECTORS, HINGES, limb_bodies, limb_chain, limb_root_parent

GRAVITY_MPS2 = 9.81


@dataclass(frozen=True)
class EffectorIndex:
    """Ids of one end effector's parts."""

    name: str
    site: int
    """The effector site (palm/fingertip or toe), the point that grips and touches."""
    body: int
    """Hand or foot body."""
    geom: int
    """Hand or foot collision geom (its wall contact ends Reached / Gave-Up)."""
    grip_eq: int
    """Its main ``connect`` equality (the grip at :attr:`site`)."""
    grip_site: int
    """World site the main grip holds the effector site to."""
    grip_body_sites: tuple[int, ...]
    """Every gripping point on the effector: the hand site; a foot's toe and heel sites."""
    grip_world_sites: tuple[int, ...]
    """World site each gripping point is held to."""
    grip_eqs: tuple[int, ...]
    """Equality of each gripping point."""
    chain: np.ndarray
    """Actuator indices of its limb chain (paper Fig. 3), which is also its JT chain (Fig. 8)."""
    support_path: np.ndarray
    """Actuator indices of every DOF between the root and the effector (spine + arm, or leg)."""
    limb_bodies: np.ndarray
    """Body ids moved by the limb chain, proximal first."""
    root_parent: int
    """Body the limb hangs from (torso for arms, pelvis for legs)."""


@dataclass(frozen=True)
class BallJointIndex:
    """A ball joint and its three actuators."""

    joint: int
    qposadr: int
    """Address of its quaternion in ``qpos``."""
    actuators: np.ndarray
    """Its three actuators."""
    gear: np.ndarray
    """(3, 3): row k is actuator k's gear axis in the child body's frame."""


class ClimberModel:
    """Thin named-access layer over a compiled climber scene."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.nu = model.nu
        self.root_body = model.body("pelvis").id
        self.torso_body = model.body("torso").id
        self.wall_geom = model.geom("wall").id
        self.floor_geom = model.geom("floor").id
        self.total_mass_kg = float(model.body_subtreemass[self.root_body])
        self.actuator = np.array([model.actuator(h.name).id for h in HINGES])
        if not np.array_equal(self.actuator, np.arange(model.nu)):
            raise ValueError("actuators must be declared in HINGES order")
        self.dof_joint = np.array([model.actuator_trnid[a, 0] for a in self.actuator])
        self.dof_body = np.array([model.jnt_bodyid[j] for j in self.dof_joint])
        # Axis of each actuated DOF in its child body's frame: a hinge's axis or a ball gear.
        axes = []
        for a, j in zip(self.actuator, self.dof_joint, strict=True):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                axes.append(model.jnt_axis[j].copy())
            else:
                axes.append(model.actuator_gear[a, :3].copy())
        self.dof_axis_local = np.array(axes)
        self.dof_subtree_mass_kg = model.body_subtreemass[self.dof_body].copy()
        qadr, vadr = [], []
        for j in self.dof_joint:
            qadr.append(model.jnt_qposadr[j])
            vadr.append(model.jnt_dofadr[j])
        self.joint_qposadr = np.array(qadr)
        # dof_to_actuator @ qfrc[6:] maps a generalized force on the 26 joint DOFs to the actuator
        # forces that produce it (rows: hinge gear 1, or a ball joint's orthonormal gear axes).
        self.dof_to_actuator = np.zeros((self.nu, model.nv - 6))
        for a, (j, v) in enumerate(zip(self.dof_joint, vadr, strict=True)):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                self.dof_to_actuator[a, v - 6] = model.actuator_gear[a, 0]
            else:
                self.dof_to_actuator[a, v - 6 : v - 3] = model.actuator_gear[a, :3]
        self.ancestors = self._ancestor_matrix()
        balls = []
        for j in range(model.njnt):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
                acts = np.flatnonzero(self.dof_joint == j)
                balls.append(BallJointIndex(j, int(model.jnt_qposadr[j]), acts, model.actuator_gear[acts, :3].copy()))
        self.ball_joints: tuple[BallJointIndex, ...] = tuple(balls)
        self.effectors: tuple[EffectorIndex, ...] = tuple(self._effector(e) for e in EFFECTORS)

    def _ancestor_matrix(self) -> np.ndarray:
        """``A[b, i]`` is True when DOF ``i`` moves body ``b`` (DOF's body is ``b`` or an ancestor)."""
        m = self.model
        out = np.zeros((m.nbody, self.nu), dtype=bool)
        for b in range(m.nbody):
            chain = set()
            k = b
            while k > 0:
                chain.add(k)
                k = m.body_parentid[k]
            out[b] = [db in chain for db in self.dof_body]
        return out

    def _effector(self, name: str) -> EffectorIndex:
        m = self.model
        chain = np.array([m.actuator(n).id for n in limb_chain(name)])
        body = m.body(name).id
        return EffectorIndex(
            name=name,
            site=m.site(name).id,
            body=body,
            geom=m.geom(name).id,
            grip_eq=m.equality(f"{name}_grip").id,
            grip_site=m.site(f"{name}_grip").id,
            grip_body_sites=tuple(m.site(b).id for b, _ in grip_pairs(name)),
            grip_world_sites=tuple(m.site(w).id for _, w in grip_pairs(name)),
            grip_eqs=tuple(m.equality(w).id for _, w in grip_pairs(name)),
            chain=chain,
            support_path=np.flatnonzero(self.ancestors[body]),
            limb_bodies=np.array([m.body(b).id for b in limb_bodies(name)]),
            root_parent=m.body(limb_root_parent(name)).id,
        )

    def effector(self, name: str) -> EffectorIndex:
        """Ids of the effector called ``name``."""
        for e in self.effectors:
            if e.name == name:
                return e
        raise KeyError(name)
