"""The control tick's numeric hot path, in C (``_hotpath.c``, built at install, loaded with ctypes).

One call per tick computes the DOF frames, gravity compensation (paper Sec. V-C), the grip support
(:mod:`~wallclimb.control.support`), the touch-wall forces with their strength bound and their torques
(:mod:`~wallclimb.control.touch_wall`) and the PD controls (:class:`~wallclimb.control.pd.PdTargets`),
reading MuJoCo's live arrays through pointers taken once. The same library holds the PD targets'
ramps (:mod:`wallclimb.control.move_ramp`) and the effort and grip-force meters. The C file is the
one implementation of these laws; ``tests/oracles/`` writes them out in numpy, and
``tests/test_hotpath.py`` checks that both agree and, through the oracles, MuJoCo's own Jacobians.
The C structs' mirrors and the library's loading are in :mod:`wallclimb.control.kernel`.
"""

from __future__ import annotations

import ctypes
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from wallclimb.control.kernel import (
    MAX_EFFECTORS,
    MAX_NU,
    MAX_POINTS,
    MAX_ROWS,
    ControlState,
    Hot,
    library,
    mujoco_function,
    ptr,
)
from wallclimb.control.pd import PdTargets
from wallclimb.control.pose_metric import PoseMetric
from wallclimb.control.support import GripSupport
from wallclimb.control.touch_wall import TouchWallControl

if TYPE_CHECKING:
    from wallclimb.control.move_ramp import HotRamp
from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel

ClosingEntry = tuple[int, np.ndarray, np.ndarray, float, float]
"""A grip site closing onto its hold: ``(world site, from m, to m, t0 s, t1 s)``."""


class HotPath:
    """Binds the C tick to one controller's model, data, targets and support."""

    def __init__(
        self,
        climber: ClimberModel,
        data: mujoco.MjData,
        pd: PdTargets,
        support: GripSupport,
        touch: TouchWallControl,
        pose_metrics: list[PoseMetric] | None = None,
    ) -> None:
        self._lib = library()
        self._c = climber
        self._data = data
        self._support = support
        self._touch_law = touch
        m = climber.model
        nu = climber.nu
        if nu > MAX_NU:
            raise ValueError(f"{nu} actuators exceed the hot path's buffer of {MAX_NU}")
        neff = len(climber.effectors)
        keep: list[np.ndarray] = []  # every array the C side points into stays referenced here

        def own(a: np.ndarray, dtype: type) -> int:
            arr: np.ndarray = np.ascontiguousarray(a, dtype=dtype)
            keep.append(arr)
            return ptr(arr)

        h = Hot()
        h.nu = nu
        h.nball = len(climber.ball_joints)
        for name in ("xmat", "xanchor", "subtree_com", "subtree_linvel", "cvel", "qpos", "actuator_length", "ctrl"):
            setattr(h, name, ptr(getattr(data, name)))
        h.nv = m.nv
        h.qvel = ptr(data.qvel)
        h.velocity_map = own(pd.velocity_map, np.float64)
        h.dof_body = own(climber.dof_body, np.int32)
        h.dof_joint = own(climber.dof_joint, np.int32)
        h.dof_axis = own(climber.dof_axis_local, np.float64)
        h.dof_mass = own(climber.dof_subtree_mass_kg, np.float64)
        h.inv_kp = own(1.0 / m.actuator_gainprm[:, 0], np.float64)
        h.ball_qadr = own(np.array([b.qposadr for b in climber.ball_joints]), np.int32)
        h.ball_acts = own(np.concatenate([b.actuators for b in climber.ball_joints]), np.int32)
        h.ball_gear = own(np.array([b.gear for b in climber.ball_joints]), np.float64)
        h.root_body = climber.root_body
        h.torso_body = climber.torso_body
        h.weight_n = climber.total_mass_kg * GRAVITY_MPS2
        h.gravity = GRAVITY_MPS2
        for name in ("kx", "dx", "ky", "dy", "kr", "dr"):
            setattr(h, name, float(getattr(support, f"_{name}")))
        path = np.zeros((neff, nu), dtype=np.uint8)
        for k, e in enumerate(climber.effectors):
            path[k, e.support_path] = 1
        h.path_mask = own(path, np.uint8)
        self._points = np.zeros((MAX_POINTS, 3))
        self._weights = np.zeros(MAX_POINTS)
        self._point_effector = np.zeros(MAX_POINTS, dtype=np.int32)
        self._centroid = np.zeros(3)
        self._inverse = np.zeros(6)
        self.touch_points = np.zeros((neff, 3))
        """This tick's sites of the reaching effectors (world, m; the first :attr:`_h.ntouch` rows)."""
        self.touch_forces = np.zeros((neff, 3))
        """This tick's touch-wall forces :math:`s F_v` of the reaching effectors (N, world), from C."""
        self._touch_mask = np.zeros((neff, nu), dtype=np.uint8)
        self.touch_scale = np.ones(neff)
        """The strength bound's factor of each reaching effector's touch force this tick (1: not scaled)."""
        self._touch_bound: float | None = None
        h.actuator_velocity = ptr(data.actuator_velocity)
        h.bias_velocity = own(m.actuator_biasprm[:, 2], np.float64)
        h.limit = own(m.actuator_forcerange[:, 1], np.float64)
        h.site_xpos = ptr(data.site_xpos)
        self._touch_effector = np.zeros(neff, dtype=np.int32)
        h.touch_effector = ptr(self._touch_effector)
        effectors = climber.effectors
        h.effector_site = own(np.array([e.site for e in effectors]), np.int32)
        h.effector_body = own(np.array([m.site_bodyid[e.site] for e in effectors]), np.int32)
        h.effector_root = own(np.array([m.body_rootid[m.site_bodyid[e.site]] for e in effectors]), np.int32)
        h.touch_kp = own(np.array([touch._kp[e.name] for e in effectors]), np.float64)
        h.touch_kd = own(np.array([touch._kd[e.name] for e in effectors]), np.float64)
        (h.y_min, h.y_max), (h.z_min, h.z_max) = touch._y_range, touch._z_range
        self._chain_masks = []
        for e in climber.effectors:
            mask = np.zeros(nu, dtype=np.uint8)
            mask[e.chain] = 1
            self._chain_masks.append(mask)
        for name, arr in (
            ("points", self._points),
            ("weights", self._weights),
            ("point_effector", self._point_effector),
            ("centroid", self._centroid),
            ("inverse", self._inverse),
            ("touch_points", self.touch_points),
            ("touch_forces", self.touch_forces),
            ("touch_mask", self._touch_mask),
            ("touch_scale", self.touch_scale),
            ("angle", pd.angle),
            ("angle_mask", pd.angle_mask),
            ("spring_max", pd.spring_max),
            ("damping_max", pd.damping_max),
            ("target_quat", pd.quat),
            ("ball_active", pd.ball_active),
        ):
            setattr(h, name, ptr(arr))
        self.axis_world = np.zeros((nu, 3))
        self.feedforward = np.zeros(nu)
        self.grip_force = np.zeros((neff, 3))
        self.wrench = np.zeros(6)
        for name in ("axis_world", "feedforward", "grip_force", "wrench"):
            setattr(h, name, ptr(getattr(self, name)))
        h.distribution = 1 if support.gains.distribution == "effort" else 0
        h.inv_limit = own(support.inv_limit, np.float64)
        h.wrench_weights = own(support.wrench_weights, np.float64)
        h.regularisation = support.regularisation
        self._row_effector = np.zeros(MAX_ROWS, dtype=np.int32)
        self._row_dir = np.zeros((MAX_ROWS, 3))
        self._row_bound = np.zeros(MAX_ROWS)
        self._caps = np.full(neff, np.inf)
        self.point_force = np.zeros((MAX_POINTS, 3))
        """The effort solve's force at each gripping point of the layout (N, world)."""
        for name, arr in (
            ("row_effector", self._row_effector),
            ("row_dir", self._row_dir),
            ("row_bound", self._row_bound),
            ("caps", self._caps),
            ("point_force", self.point_force),
        ):
            setattr(h, name, ptr(arr))
        metrics = pose_metrics or []
        h.xquat = ptr(data.xquat)
        h.npose = len(metrics)
        if metrics:
            h.pose_parent = own(np.array([pm.parent for pm in metrics]), np.int32)
            h.pose_parts = own(np.array([pm.parts for pm in metrics]), np.int32)
            self._pose_desired = np.ascontiguousarray([pm.desired for pm in metrics], dtype=np.float64)
            keep.append(self._pose_desired)
            h.pose_desired = ptr(self._pose_desired)
        self.pose_out = np.zeros(max(1, len(metrics)))
        h.pose_out = ptr(self.pose_out)
        self._keep = keep
        self._h = h
        self._touch_law = touch
        # A route's target law (TouchTargetControl) keeps each effector's target point in arrays the C reads;
        # the free wall's effectors have none (Eq. 3 to the nearest point of the face).
        targets = touch.target_arrays()
        for name, arr in zip(("target_given", "target_point", "target_normal"), targets, strict=True):
            setattr(h, name, ptr(arr))
        keep.extend(targets)
        h.approach_m, h.standoff_m = touch.approach_m, touch.standoff_m
        self._ref = ctypes.byref(h)
        self._reaching: list[int] = []
        c = ControlState()
        c.model, c.data = m._address, data._address
        c.subtree_vel = mujoco_function("mj_subtreeVel")
        c.hot = ctypes.addressof(h)
        self._ramp_slots = np.zeros(MAX_EFFECTORS, dtype=np.uintp)
        """Each limb's ramp (``wc_ramp*``; 0: none, or arrived: the C tick clears the slot of a ramp that arrives)."""
        self._ramps: list[HotRamp | None] = [None] * MAX_EFFECTORS
        c.ramp = ptr(self._ramp_slots)
        self._release_effector = np.zeros(MAX_EFFECTORS, dtype=np.int32)
        self._release = np.zeros((4, MAX_EFFECTORS))  # rows: t0, t1, f0, cap
        c.release_effector = ptr(self._release_effector)
        c.release_t0, c.release_t1, c.release_f0, c.release_cap = (ptr(row) for row in self._release)
        self._close_site = np.zeros(2 * MAX_EFFECTORS, dtype=np.int32)
        self._close_points = np.zeros((2, 2 * MAX_EFFECTORS, 3))  # from, to
        self._close_times = np.zeros((2, 2 * MAX_EFFECTORS))  # t0, t1
        c.close_site = ptr(self._close_site)
        c.close_from, c.close_to = (ptr(p) for p in self._close_points)
        c.close_t0, c.close_t1 = (ptr(row) for row in self._close_times)
        self._control = c
        self._control_ref = ctypes.byref(c)

    def set_pose_metric(self, index: int, metric: PoseMetric) -> None:
        """Replace pose metric ``index`` (same effector) by ``metric``, for a desired pose edited live."""
        self._pose_desired[index] = metric.desired

    def set_grips(self, holding: tuple[bool, ...]) -> None:
        """Take the grip layout of ``holding`` (call whenever a grip is taken or released)."""
        s = self._support
        layout = s.layout(holding)
        h = self._h
        h.wall_distance_m = s.wall_distance_m
        h.line_y_m = s.line_y_m
        if layout is None:
            h.npoints = 0
            return
        n = len(layout.points)
        if n > MAX_POINTS:
            raise ValueError(f"{n} gripping points exceed the hot path's buffer of {MAX_POINTS}")
        self._points[:n] = layout.points
        self._weights[:n] = layout.weights
        for i, _, first, count in layout.groups:
            self._point_effector[first : first + count] = i
        rows = layout.rows
        # Linear rows, then room for the cuts (WC_MAX_CUTS = 6 per capped effector).
        if len(rows) + 6 * len(self._caps) > MAX_ROWS:
            raise ValueError(f"{len(rows)} grip rows exceed the hot path's buffer of {MAX_ROWS}")
        for j, (e, direction, bound) in enumerate(rows):
            self._row_effector[j] = e
            self._row_dir[j] = direction
            self._row_bound[j] = bound
        h.nrows = len(rows)
        self._caps[:] = layout.caps
        h.effort_weight = layout.effort_weight
        self._centroid[:] = layout.centroid
        i00, i01, i02, i11, i12, i22 = layout.inverse
        self._inverse[:] = (i00, i01, i02, i11, i12, i22)
        h.sum_weights = layout.sw
        h.npoints = n

    @property
    def caps_n(self) -> np.ndarray:
        """Per-effector magnitude caps (N) of this tick's effort solve, read by the C code every tick.

        :meth:`set_grips` resets them to the grip layout's human caps; a controller may lower one in
        place for a tick (the release ramp: unloading a grip before it lets go).
        """
        return self._caps

    def set_wall_distance(self, wall_distance_m: float) -> None:
        """The grip support's target: centre of mass at x = -``wall_distance_m`` (a tilted wall moves it)."""
        self._support.wall_distance_m = wall_distance_m
        self._h.wall_distance_m = wall_distance_m

    def set_reaching(self, reaching: list[int]) -> None:
        """The effectors whose touch-wall force acts this tick (their chain masks)."""
        self._reaching = list(reaching)
        for k, i in enumerate(reaching):
            self._touch_mask[k] = self._chain_masks[i]
            self._touch_effector[k] = i
        self._h.ntouch = len(reaching)

    @property
    def touch_bound(self) -> float | None:
        """Largest share of a chain joint's strength the touch-wall force may need (``None``: Eq. 3 as is).

        The C tick scales each reaching effector's force :math:`F` by the :math:`s` of
        :func:`touch_wall.strength_scale`, from the chain's torques :math:`J^T F` it computes anyway
        and their damping :math:`-k_d \\dot q` (the PD follows the limb in Reached, so its spring is
        zero); :attr:`touch_forces` holds :math:`s F` afterwards. The reference is
        :meth:`TouchWallControl.torques` with ``bound``.
        """
        return self._touch_bound

    @touch_bound.setter
    def touch_bound(self, fraction: float | None) -> None:
        self._touch_bound = None if fraction is None else float(fraction)
        self._h.touch_bounded = 0 if fraction is None else 1
        self._h.touch_fraction = 0.0 if fraction is None else float(fraction)

    def update_wrench(self) -> int:
        """Compute the desired wrench :math:`b` into :attr:`wrench` (``wc_wrench``, after ``mj_subtreeVel``);
        return its address."""
        mujoco.mj_subtreeVel(self._c.model, self._data)
        self._lib.wc_wrench(self._ref)
        return int(self.wrench.ctypes.data)

    def desired_wrench(self) -> list[float]:
        """The grip support's desired wrench :math:`b` now (``wc_wrench``; brings the COM velocity up to date)."""
        mujoco.mj_subtreeVel(self._c.model, self._data)
        self._lib.wc_wrench(self._ref)
        return self.wrench.tolist()

    def pose_metrics(self) -> list[float]:
        """Every pose metric (in the order given), from the current ``data.xquat``."""
        self._lib.wc_pose_metrics(self._ref)
        return self.pose_out.tolist()

    @property
    def control_address(self) -> int:
        """The address of the ``wc_control`` struct (the stepping loop runs :meth:`control_tick` in C)."""
        return ctypes.addressof(self._control)

    def set_ramp(self, i: int, ramp: HotRamp | None) -> None:
        """Limb ``i``'s ramp of PD targets, advanced by every :meth:`control_tick` until it arrives (``None``: none)."""
        self._ramps[i] = ramp
        self._ramp_slots[i] = 0 if ramp is None else ramp.address

    def ramp_arrived(self, i: int) -> bool:
        """Whether limb ``i`` has no ramp running (none was set, or the C tick dropped it on arrival)."""
        return not self._ramp_slots[i]

    def set_releases(self, releases: list[tuple[int, float, float, float, float]]) -> None:
        """The release ramps: ``(effector, t0 s, t1 s, F0 N, cap N)`` of each grip about to let go.

        Every :meth:`control_tick` caps the effort solve's force on each at
        :math:`\\min(\\bar F, F_0 (1 - s(\\min(1, (t - t_0) / \\max(t_1 - t_0, 10^{-9})))))`, :math:`s` the
        minimum-jerk profile (:mod:`wallclimb.control.effort_shaping`).
        """
        for k, (i, t0, t1, f0, cap) in enumerate(releases):
            self._release_effector[k] = i
            self._release[:, k] = (t0, t1, f0, cap)
        self._control.nrelease = len(releases)

    def set_closings(self, closings: list[ClosingEntry]) -> None:
        """The grips closing onto their holds (:data:`ClosingEntry` each).

        Every :meth:`control_tick` puts each world site at :math:`p_0 + s(\\tau) (p_1 - p_0)`,
        :math:`\\tau = \\min(1, \\max(0, (t - t_0) / (t_1 - t_0)))`, :math:`s` the minimum-jerk profile
        (:mod:`wallclimb.control.grip_closing`).
        """
        for k, (site, p0, p1, t0, t1) in enumerate(closings):
            self._close_site[k] = site
            self._close_points[0, k], self._close_points[1, k] = p0, p1
            self._close_times[:, k] = (t0, t1)
        self._control.nclose = len(closings)

    def control_tick(self, com_velocity_fresh: bool = False) -> None:
        """The part of the control tick that runs at every tick: the ramps, the release caps, then :meth:`tick`'s
        feed-forward and controls (``wc_control_tick``; the stepping loop runs the same C without Python)."""
        self._lib.wc_control_tick(self._control_ref, 1 if com_velocity_fresh else 0)

    def tick(self, com_velocity_fresh: bool = False) -> None:
        """Feed-forward and controls for this tick, written into ``data.ctrl``.

        ``com_velocity_fresh``: ``mj_subtreeVel`` already ran this tick (a route's one-sided feet), so it is
        not computed again.
        """
        if self._h.npoints and not com_velocity_fresh:
            mujoco.mj_subtreeVel(self._c.model, self._data)  # the posture term needs the COM velocity
        self._lib.wc_tick(self._ref)
