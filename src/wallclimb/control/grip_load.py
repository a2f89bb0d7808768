"""The live load on each effector's grip: constraint force and wall contact force (world frame, N).

A grip is one ``connect`` equality per gripping point (:mod:`wallclimb.control.grips`); each
contributes three rows to MuJoCo's constraint solution. With :math:`r = p_1 - p_2` (the effector's
point minus its world grip site) and :math:`J = \\partial r / \\partial q`, MuJoCo applies
:math:`J^T f` with :math:`f` = ``data.efc_force`` of those rows, so :math:`f` is the force on the
effector at its point, in world coordinates. An effector's grip force is the sum over its gripping
points (hand: one; foot: toe and heel):

.. math:: F_e = \\sum_{k \\in grips(e)} f_k

``peak_grip_force_bw`` in ``summary.json`` is :math:`\\max_t |F_e| / (m g)` (measured by
:mod:`wallclimb.simulation.grip_forces` in every mode). The wall's contact force on
the effector's geom (``mj_contactForce``, turned into world coordinates by the contact frame) is the
other part of what the wall does to the effector; grip strength (:mod:`wallclimb.control.grip_strength`)
judges their sum, against what the effector's hold carries: with the face's outward normal
:math:`\\hat n` and up axis :math:`\\hat u`, :math:`F_n = F \\cdot \\hat n`, :math:`F_t = F - F_n \\hat n`,
:math:`F_u = F \\cdot \\hat u`, a hand's excess over its hold's pull :math:`P` and friction :math:`\\mu`, and a
foot's pull off its ledge and slide along it (tolerance :math:`\\epsilon`), are

.. math::

    e_{hand} = \\sqrt{|F_t|^2 + \\max(0, -F_n)^2} - P - \\mu \\max(0, F_n), \\qquad
    e_{foot} = -F_n - \\mu F_u^+ - \\epsilon, \\qquad
    s_{foot} = \\max(-F_u - \\mu F_n^+,\\ |F_y| - \\mu (F_n^+ + F_u^+)) - \\epsilon

(> 0: over). Both the load and the excess are one law of the C kernel (``wc_grip_load``,
``wc_grip_judge``): grip strength calls it at a tick it runs in Python, and the stepping loop calls the
same function after each step to hand the tick to Python as soon as a grip is over its limit.
"""

from __future__ import annotations

import ctypes

import mujoco
import numpy as np

from wallclimb.control.kernel import GripLimitsState, library, mujoco_function, ptr
from wallclimb.model.climber import ClimberModel


class GripLoad:
    """Per-effector grip constraint force, wall contact force and excess over the hold's limit, refreshed
    by :meth:`update` (the loads) or :meth:`judge` (the loads and the excess) in the C kernel."""

    def __init__(self, climber: ClimberModel) -> None:
        m = climber.model
        n = len(climber.effectors)
        self._eq_effector = np.full(max(1, m.neq), -1, dtype=np.int32)
        self._eq_point = np.zeros(max(1, m.neq), dtype=np.int32)
        for k, e in enumerate(climber.effectors):
            self._eq_effector[list(e.grip_eqs)] = k
            self._eq_point[list(e.grip_eqs)] = range(len(e.grip_eqs))
        self._effector_geom = np.array([e.geom for e in climber.effectors], dtype=np.int32)
        self.point_n = np.zeros((n, 2, 3))
        """(4, 2, 3) grip constraint force at each gripping point (a hand's one, a foot's toe and heel)."""
        self.grip_n = np.zeros((n, 3))
        """(4, 3) grip constraint force on each effector (N, world)."""
        self.contact_n = np.zeros((n, 3))
        """(4, 3) wall contact force on each effector's geom (N, world)."""
        self.excess = np.full(n, -np.inf)
        """Per effector (after :meth:`judge`): a hand's excess over its hold's limit, a foot's pull off its
        ledge (N; > 0: over; -inf: not rated)."""
        self.slip = np.full(n, -np.inf)
        """Per effector (after :meth:`judge`): a foot's slide along its ledge beyond friction (N; > 0: it slides)."""
        self.holding = np.zeros(n, dtype=np.uint8)
        """The holding pattern :meth:`judge` rates (set it before each call, or bind the controller's)."""
        self.judged = np.zeros(n, dtype=np.int32)
        """Whether each effector's hold has a limit (1) or is not rated (0)."""
        self.pull_n = np.zeros(n)
        """Each rated hand's pull limit (N)."""
        self.friction = np.zeros(n)
        """Each rated effector's hold friction."""
        self.normal = np.array([-1.0, 0.0, 0.0])
        """The face's outward normal (world)."""
        self.up = np.array([0.0, 0.0, 1.0])
        """Up the face (world)."""
        self.over_s = np.zeros(n)
        """How long each grip has been over its limit without a break (s; 0: within it; :meth:`clock`)."""
        self.max_overload_s = np.zeros(n)
        """Longest stretch each grip stayed over its limit (s)."""
        self.limit_s = np.full(n, np.inf)
        """How long each grip may stay over its limit before grip strength decides (s)."""
        self._is_hand = np.array([e.name.endswith("hand") for e in climber.effectors], dtype=np.int32)
        g = GripLimitsState()
        g.model = m._address
        g.contact_force = mujoco_function("mj_contactForce")
        g.neff = n
        g.wall_geom = climber.wall_geom
        for name in ("eq_effector", "eq_point", "effector_geom", "is_hand"):
            setattr(g, name, ptr(getattr(self, "_" + name)))
        for name in ("holding", "judged", "pull_n", "friction", "normal", "up", "grip_n", "point_n", "contact_n"):
            setattr(g, name, ptr(getattr(self, name)))
        g.excess, g.slip = ptr(self.excess), ptr(self.slip)
        g.over_s, g.max_overload_s, g.limit_s = ptr(self.over_s), ptr(self.max_overload_s), ptr(self.limit_s)
        self._g = g
        self._ref = ctypes.byref(g)
        lib = library()
        self._load, self._judge, self._clock = lib.wc_grip_load, lib.wc_grip_judge, lib.wc_grip_clock

    @property
    def state(self) -> GripLimitsState:
        """The C struct (the foot tolerance ``tolerance_n`` is set here)."""
        return self._g

    @property
    def address(self) -> int:
        """The address of the C struct, for the stepping loop (:mod:`wallclimb.simulation.stepping`)."""
        return ctypes.addressof(self._g)

    def bind_holding(self, holding: np.ndarray) -> None:
        """Rate ``holding`` (a live boolean array, e.g. the controller's) from now on."""
        if holding.dtype != np.bool_ or not holding.flags.c_contiguous:
            raise ValueError("the holding pattern must be a C-contiguous boolean array")
        self.holding = holding
        self._g.holding = ptr(holding)

    def update(self, data: mujoco.MjData) -> None:
        """Read this step's constraint forces (after ``mj_step``): :attr:`grip_n`, :attr:`point_n`,
        :attr:`contact_n`."""
        self._load(self._ref, data._address)

    def judge(self, data: mujoco.MjData) -> bool:
        """:meth:`update`, then each rated effector's :attr:`excess` and :attr:`slip`; whether any is over."""
        return bool(self._judge(self._ref, data._address))

    def clock(self, dt_s: float) -> int:
        """After :meth:`judge`, the over-load clocks over a tick of ``dt_s``: each rated grip over its limit counts
        on, one within it is set to zero (``wc_grip_clock``). Returns the grips whose clock passed
        :attr:`limit_s`, a bit each."""
        return int(self._clock(self._ref, dt_s, 1))
