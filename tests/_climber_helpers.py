"""Shared helpers of the core tests (model, control, climbing): independent truths from MuJoCo.

Not a test module (no ``test_`` prefix); the test files import it directly (pytest puts ``tests/``
on ``sys.path``). Everything here computes from MuJoCo's own functions or plain numpy, never from
the controller code under test.
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.builder import CLIMBER_FILE, BuiltScene, SceneSpec, build_scene
from wallclimb.model.skeleton import HINGES

SIZES: tuple[tuple[float, float], ...] = ((1.75, 70.0), (1.4, 40.0), (2.1, 130.0), (1.4, 130.0), (2.1, 40.0))
"""(height m, mass kg): the default adult and the four corners of the accepted range."""


@functools.lru_cache(maxsize=8)
def scene(height_m: float = 1.75, mass_kg: float = 70.0) -> BuiltScene:
    """The built scene of one body size (cached: the MJCF text is immutable; never mutate ``.model``)."""
    return build_scene(SceneSpec(body=BodyDimensions(height_m, mass_kg)))


def fresh_model(height_m: float = 1.75, mass_kg: float = 70.0) -> mujoco.MjModel:
    """A new compiled model of one body size (tests may mutate it)."""
    s = scene(height_m, mass_kg)
    return mujoco.MjModel.from_xml_string(s.scene_xml, assets={CLIMBER_FILE: s.climber_xml.encode()})


def keyframe_data(model: mujoco.MjModel) -> mujoco.MjData:
    """Data reset to the ``start`` keyframe, forward-computed."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("start").id)
    mujoco.mj_forward(model, data)
    return data


def moment_matrix(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """MuJoCo's actuator moment matrix, dense (nu, nv): ``qfrc_actuator = M^T actuator_force``.

    Valid after ``mj_fwdPosition`` (or ``mj_forward`` / ``mj_step``).
    """
    dense = np.zeros((model.nu, model.nv))
    mujoco.mju_sparse2dense(dense, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind)
    return dense


def site_jacobian(model: mujoco.MjModel, data: mujoco.MjData, site: int) -> np.ndarray:
    """Translational Jacobian (3, nv) of a site, from ``mj_jacSite``."""
    jacp = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, None, site)
    return jacp


def random_unit_quat(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def axis_angle_quat(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation by ``angle_rad`` about ``axis``."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    return np.concatenate(([np.cos(angle_rad / 2)], np.sin(angle_rad / 2) * axis))


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product via MuJoCo."""
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return out


def quat_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Rotation angle (rad) between two unit quaternions."""
    return float(2.0 * np.arccos(min(1.0, abs(float(np.dot(a, b))))))


def rotation_vector(q: np.ndarray) -> np.ndarray:
    """Axis times angle of a unit quaternion, angle in [0, pi] (plain numpy)."""
    q = np.asarray(q, dtype=float)
    if q[0] < 0:
        q = -q
    s = np.linalg.norm(q[1:])
    if s < 1e-15:
        return 2.0 * q[1:]
    return q[1:] / s * 2.0 * np.arctan2(s, q[0])


def random_qpos(model: mujoco.MjModel, rng: np.random.Generator, max_ball_angle_rad: float = 2.5) -> np.ndarray:
    """A random configuration: random root pose, random ball-joint rotations, random hinge angles in range."""
    qpos = model.qpos0.copy()
    for j in range(model.njnt):
        adr = model.jnt_qposadr[j]
        kind = model.jnt_type[j]
        if kind == mujoco.mjtJoint.mjJNT_FREE:
            qpos[adr : adr + 3] = rng.uniform(-1.0, 1.0, 3) + np.array([0.0, 0.0, 1.5])
            qpos[adr + 3 : adr + 7] = random_unit_quat(rng)
        elif kind == mujoco.mjtJoint.mjJNT_BALL:
            qpos[adr : adr + 4] = axis_angle_quat(rng.normal(size=3), rng.uniform(0.0, max_ball_angle_rad))
        else:
            lo, hi = model.jnt_range[j]
            qpos[adr] = rng.uniform(lo, hi)
    return qpos


def chain_dofs(model: mujoco.MjModel, effector: str, dof_names: tuple[str, ...]) -> np.ndarray:
    """Velocity-space indices of the joints that the named actuated DOFs belong to."""
    joints = sorted({model.joint(h.joint).id for h in HINGES if h.name in dof_names})
    out: list[int] = []
    for j in joints:
        n = 3 if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL else 1
        out.extend(range(model.jnt_dofadr[j], model.jnt_dofadr[j] + n))
    return np.array(out)


def with_trunk_welded(built: BuiltScene, qpos: np.ndarray) -> mujoco.MjModel:
    """The scene with the pelvis and the torso welded to the world where they are in ``qpos``.

    Uses MjSpec to add one world site per trunk body at that body's pose and a site-form ``weld``
    from the body's own site (``pelvis``, ``torso``: at the body origin, body-aligned) to it. The
    trunk is then held still (as still as MuJoCo's soft constraint makes it) while the limbs move.
    """
    spec = mujoco.MjSpec.from_string(built.scene_xml, include={CLIMBER_FILE: built.climber_xml.encode()})
    probe = spec.compile()
    data = mujoco.MjData(probe)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(probe, data)
    for body in ("pelvis", "torso"):
        b = probe.body(body).id
        spec.worldbody.add_site(name=f"hold_{body}", pos=data.xpos[b].copy(), quat=data.xquat[b].copy())
        spec.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            name1=body,
            name2=f"hold_{body}",
            solref=[0.002, 1.0],
        )
    return spec.compile()


def move_site(
    model: mujoco.MjModel, qpos: np.ndarray, site: int, target: np.ndarray, dofs: np.ndarray, iterations: int = 200
) -> np.ndarray:
    """Damped least squares on ``mj_jacSite`` over ``dofs``: a copy of ``qpos`` with ``site`` at ``target``."""
    data = mujoco.MjData(model)
    q = qpos.copy()
    dq = np.zeros(model.nv)
    for _ in range(iterations):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        err = target - data.site_xpos[site]
        if np.linalg.norm(err) < 1e-6:
            break
        J = site_jacobian(model, data, site)[:, dofs]
        dq[:] = 0.0
        dq[dofs] = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(3), err)
        mujoco.mj_integratePos(model, q, dq, 1.0)
    return q


def grip_equalities(model: mujoco.MjModel, effector: str) -> list[int]:
    """Every site-form ``connect`` equality that holds a site of the effector's body (its grip points)."""
    body = model.body(effector).id
    return [
        i
        for i in range(model.neq)
        if model.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT
        and model.eq_objtype[i] == mujoco.mjtObj.mjOBJ_SITE
        and model.site_bodyid[model.eq_obj1id[i]] == body
    ]


def release_all_grips(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Deactivate every ``connect`` equality (the grips), leaving other equalities (welds) alone."""
    for i in range(model.neq):
        if model.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT:
            data.eq_active[i] = 0


def contact_between(model: mujoco.MjModel, data: mujoco.MjData, geom_a: int, geom_b: int) -> bool:
    """Whether MuJoCo reports a contact between the two geoms."""
    g = data.contact.geom[: data.ncon]
    return bool(np.any(((g[:, 0] == geom_a) & (g[:, 1] == geom_b)) | ((g[:, 0] == geom_b) & (g[:, 1] == geom_a))))


def warnings_set(data: mujoco.MjData) -> dict[str, int]:
    """MuJoCo warning counters that are non-zero, by name."""
    return {
        mujoco.mjtWarning(i).name: int(data.warning[i].number)
        for i in range(len(data.warning))
        if data.warning[i].number
    }


def write_limb_pose(
    model: mujoco.MjModel,
    qpos: np.ndarray,
    hinges: list[tuple[int, float]],
    balls: list[tuple[int, np.ndarray]],
    ball_qposadr: list[int],
) -> None:
    """Write a solved limb pose into ``qpos``: each hinge actuator's joint angle, each ball joint's
    quaternion (``ball_qposadr[k]``: the ``qposadr`` of ball joint ``k``), for MuJoCo's own kinematics."""
    for act, angle in hinges:
        qpos[model.jnt_qposadr[model.actuator_trnid[act, 0]]] = angle
    for k, q in balls:
        adr = ball_qposadr[k]
        qpos[adr : adr + 4] = q
