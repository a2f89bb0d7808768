"""The columns and constants of a run's ``trajectory.npz`` (what ``TrajectoryRecorder`` is made with).

A row per recording period: time, ``qpos`` (nq), ``qvel`` (nv), the centre of mass (3), each of the
k = 4 effectors' state code, grip flag, grip point and site position (k x 3, m), and every
actuator's force (nu, N m); route mode adds each effector's held and target hold index. The
constants are written once per file: names, torque limits, the scene's MJCF text and, in route
mode, the holds (world points, wall-frame ``(y, z)``, kinds, ids, capture radii, pull limits).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.holds import RouteHolds
from wallclimb.model.builder import BuiltScene
from wallclimb.model.skeleton import EFFECTORS, HINGES


def record_fields(model: mujoco.MjModel, route: bool) -> dict[str, tuple[tuple[int, ...], Any]]:
    """Each recorded column's per-row shape and dtype (route mode: ``route``)."""
    k = len(EFFECTORS)
    return {
        "time_s": ((), np.float64),
        "qpos": ((model.nq,), np.float64),
        "qvel": ((model.nv,), np.float64),
        "com_m": ((3,), np.float64),
        "state": ((k,), np.int8),
        "holding": ((k,), np.bool_),
        "grip_point_m": ((k, 3), np.float64),
        "effector_pos_m": ((k, 3), np.float64),
        "joint_torque_nm": ((model.nu,), np.float64),
    } | ({"held_hold": ((k,), np.int16), "target_hold": ((k,), np.int16)} if route else {})


def trajectory_constants(
    model: mujoco.MjModel, scene: BuiltScene, route_holds: RouteHolds | None
) -> dict[str, np.ndarray]:
    """The arrays written once per trajectory file (route mode: with the route's holds)."""
    return {
        "effector_names": np.array(EFFECTORS),
        "joint_names": np.array([h.name for h in HINGES]),
        "state_names": np.array([s.name.lower() for s in EndEffectorState]),
        "torque_limit_nm": model.actuator_forcerange[:, 1].copy(),
        "scene_xml": np.array(scene.scene_xml),
        "climber_xml": np.array(scene.climber_xml),
    } | (_route_constants(route_holds) if route_holds is not None else {})


def _route_constants(rc: RouteHolds) -> dict[str, np.ndarray]:
    from wallclimb.routes.geometry import hold_kind_codes
    from wallclimb.routes.route import HOLD_KINDS

    route = rc.setup.route
    return {
        "hold_pos_m": rc.hold_points.copy(),
        "hold_face_yz_m": rc.hold_yz.copy(),
        "hold_kind": hold_kind_codes(route),
        "hold_kind_names": np.array(HOLD_KINDS),
        "hold_ids": np.array([h.id for h in route.holds]),
        "hold_radius_m": rc.hold_radius_m.copy(),
        "hold_pull_limit_n": rc.hold_pull_n.copy(),
    }
