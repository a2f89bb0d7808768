"""Place a route on the wall: the scene's hold geoms and each effector's start hold.

Start holds are the route's ``start`` list, or else, effector by effector (right hand, left hand,
right foot, left foot), the usable hold nearest (on the face) to where the default start layout
puts that effector for this body size, each hold used once; the feet look as much higher (or lower)
than the layout as the hands' holds turned out to be, so that the body keeps its span (each leg its
own side's span where the mean would stretch a leg, :func:`start_holds`). The start
pose is then solved onto them (:mod:`wallclimb.model.keyframe`); a layout the limbs cannot reach is
a :class:`RouteError`.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.errors import RouteError
from wallclimb.model import anthropometry as A
from wallclimb.model.builder import SceneSpec, sunk_into
from wallclimb.model.keyframe import StartPoseError, grip_targets
from wallclimb.model.mjcf import StartLayout
from wallclimb.model.skeleton import EFFECTORS, HINGES, limb_chain
from wallclimb.routes.geometry import RouteSetup, WallFrame, hold_points, holds_xml
from wallclimb.routes.planner import REACH_FRACTION
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.scene_cache import prepared_scene

STRETCHED_LEG_FRACTION = 0.18
"""A start foot whose hold lies this fraction of the leg's length farther below its own hand's hold than
the layout's span stretches the leg (the body sags onto it and the leg pulls the foot up off its ledge):
the feet then keep their own side's span. Measured on the route matrix (docs/routes.md): of
the 15 climber-route pairs, the hands' mean lift stretched 3 this far (25 % of the leg for 1.55 m on
random:2, which ran out of time at 0 degrees; 19 % for 1.95 m on random:1, which fell 1.5 s in, and on
beginner, whose own-side look finds the same holds); the next was 17 % (1.55 m on random:1: with its
own-side feet, measured on a variant that was not kept, it fell at +15 degrees). A threshold
between measured cases, not a physical constant."""


def start_holds(
    config: SimulationConfig, frame: WallFrame, excluded: frozenset[int] = frozenset()
) -> tuple[int, int, int, int]:
    """Index of each effector's start hold.

    The hands take the usable holds nearest their layout points. The feet look for theirs moved up by
    the hands' mean lift :math:`\\bar\\ell = (\\ell_r + \\ell_l)/2` (:math:`\\ell` = a hand's hold height
    less its layout height), which keeps the body's span; but if that leaves a leg *stretched*, its
    foot's hold lower under its own hand's hold than the layout's hand-to-foot span by more than
    :data:`STRETCHED_LEG_FRACTION` of the leg's length (hip height :math:`0.53\\,H`), both feet look
    again with their own side's lift :math:`\\ell_s` (each leg keeps its own side's span).

    ``excluded``: holds a foot may not start on (:func:`route_scene`: the start pose put the body into the
    floor from them).
    """
    route = config.route
    assert route is not None
    if route.start is not None:
        a, b, c, d = (route.index(h) for h in route.start)
        return a, b, c, d
    layout = grip_targets(config.body, StartLayout(), dict.fromkeys(EFFECTORS, 0.0))
    yz = np.array([[h.y_m, h.z_m] for h in route.holds])
    taken: set[int] = set()

    def nearest(e: str, lift_m: float) -> int:
        want = np.array([layout[e][1], layout[e][2] + lift_m])
        order = np.argsort(np.hypot(*(yz - want).T))
        banned = taken | excluded if e.endswith("foot") else taken
        pick = next((int(j) for j in order if int(j) not in banned and route.holds[j].usable_by(e)), None)
        if pick is None:
            raise RouteError(f"route {route.name!r}: no free hold for {e}'s start")
        return pick

    hands = []
    for e in ("right_hand", "left_hand"):
        hands.append(nearest(e, 0.0))
        taken.add(hands[-1])
    lift = {s: route.holds[j].z_m - layout[f"{s}_hand"][2] for s, j in zip(("right", "left"), hands, strict=True)}
    mean_lift = 0.5 * (lift["right"] + lift["left"])
    leg_m = A.HIP_HEIGHT * config.body.height_m

    def feet(lift_of: dict[str, float]) -> list[int]:
        out = []
        for s in ("right", "left"):
            out.append(nearest(f"{s}_foot", lift_of[s]))
            taken.add(out[-1])
        for j in out:
            taken.discard(j)
        return out

    pair = feet(dict.fromkeys(lift, mean_lift))
    stretched = any(
        (route.holds[h].z_m - route.holds[f].z_m) - (layout[f"{s}_hand"][2] - layout[f"{s}_foot"][2])
        > STRETCHED_LEG_FRACTION * leg_m
        for s, h, f in zip(("right", "left"), hands, pair, strict=True)
    )
    if stretched:
        pair = feet(lift)
    return hands[0], hands[1], pair[0], pair[1]


START_TRIES = 6
"""Starts :func:`route_scene` tries, moving a foot off a hold that puts the body into the floor each time."""


def route_scene(config: SimulationConfig) -> tuple[SceneSpec, RouteSetup]:
    """The scene spec (holds, start grips) and the route setup of a route-mode config.

    Without the route's own ``start``, a start whose solved pose puts a part of the body into the floor
    (MuJoCo's contact distance below zero at the start keyframe, :func:`floor_contacts`: on a steep
    overhang the lowest holds leave the shoes and shins under the floor, where the grips would fight
    the floor's contact) starts that side's foot on another hold, up to :data:`START_TRIES` times.
    """
    route = config.route
    assert route is not None
    frame = WallFrame(config.effective_wall_angle_deg)
    excluded: set[int] = set()
    for _ in range(START_TRIES):
        spec, setup = _route_scene(config, frame, frozenset(excluded))
        if route.start is not None:
            break
        try:
            scene = prepared_scene(spec).scene
        except RuntimeError:
            break  # the caller refuses the start (start_refusal)
        sunk = floor_contacts(scene.model, scene.start_qpos)
        if not sunk:
            break
        sides = {side for side in ("right", "left") if any(g.startswith(side) for g, _ in sunk)} or {"right", "left"}
        excluded |= {setup.start[2 if side == "right" else 3] for side in sides}
    return spec, setup


def floor_contacts(model: mujoco.MjModel, start_qpos: np.ndarray) -> list[tuple[str, float]]:
    """The body's geoms under the floor in the start pose: ``(geom name, depth m)``, from MuJoCo's contacts."""
    return sunk_into(model, start_qpos, "floor")


def refuse_start_in_floor(setup: RouteSetup, model: mujoco.MjModel, start_qpos: np.ndarray) -> None:
    """Refuse a start pose that puts the body into the floor (the route's own ``start``, or no other foot hold).

    Raises:
        RouteError: naming the deepest geom, its depth and the foot's start hold.
    """
    sunk = floor_contacts(model, start_qpos)
    if not sunk:
        return
    geom, depth = max(sunk, key=lambda g: g[1])
    side = "left" if geom.startswith("left") else "right"
    hold = setup.route.holds[setup.start[2 if side == "right" else 3]]
    raise RouteError(
        f"route {setup.route.name!r}: the start pose puts the {geom} {depth * 100:.1f} cm into the floor "
        f"({side}_foot on start hold {hold.id!r}, z = {hold.z_m:g} m); start the feet on higher holds (route key start)"
    )


def _route_scene(config: SimulationConfig, frame: WallFrame, excluded: frozenset[int]) -> tuple[SceneSpec, RouteSetup]:
    route = config.route
    assert route is not None
    start = start_holds(config, frame, excluded)
    points = hold_points(route, frame)
    grips = {
        e: (float(points[j][0]), float(points[j][1]), float(points[j][2]))
        for e, j in zip(EFFECTORS, start, strict=True)
    }
    spec = SceneSpec(
        body=config.body,
        wall=config.effective_wall,
        timestep_s=config.timestep_s,
        holds_xml=holds_xml(route, frame),
        start_grips=grips,
    )
    return spec, RouteSetup(route, frame, start)


def start_refusal(setup: RouteSetup, exc: RuntimeError) -> RouteError:
    """The one-line refusal of a start pose that cannot be solved: it names the hold a limb cannot reach."""
    route = setup.route
    if isinstance(exc, StartPoseError) and exc.effector in EFFECTORS:
        hold = route.holds[setup.start[EFFECTORS.index(exc.effector)]]
        return RouteError(
            f"route {route.name!r}: the start holds are out of reach: {exc.effector} cannot reach start hold "
            f"{hold.id!r} (y = {hold.y_m:g} m, z = {hold.z_m:g} m; {exc.miss_m * 100:.0f} cm short) with the "
            "other limbs on theirs; set the start holds closer together (route key start)"
        )
    return RouteError(f"route {route.name!r}: the start holds are out of reach ({exc})")


def straight_reach_m(model: mujoco.MjModel) -> dict[str, float]:
    """Each limb's reach: from its root joint (shoulder, hip) to its effector site with the limb straight
    (``qpos0``), measured on the compiled model."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return {e: float(np.linalg.norm(data.site(e).xpos - data.xanchor[_root_joint(model, e)])) for e in EFFECTORS}


def _root_joint(model: mujoco.MjModel, effector: str) -> int:
    """The joint of the limb's first DOF (shoulder, hip)."""
    first = limb_chain(effector)[0]
    return next(int(model.joint(h.joint).id) for h in HINGES if h.name == first)


def refuse_top_in_reach(setup: RouteSetup, model: mujoco.MjModel, start_qpos: np.ndarray) -> None:
    """Refuse a route whose top hold a hand reaches from the start (it would top out without climbing).

    Within reach: a start hold, or within the planner's reach of a shoulder in the start pose
    (:data:`~wallclimb.routes.planner.REACH_FRACTION` of the straight arm), the distance measured as the
    planner measures it (the shoulder's point on the face and its distance out from it).

    Raises:
        RouteError: naming the top hold, its height and the distance.
    """
    route, frame = setup.route, setup.frame
    top = route.top_index
    hold = route.holds[top]
    where = f"top hold {hold.id!r} (z = {hold.z_m:g} m)"
    if top in setup.start:
        raise RouteError(
            f"route {route.name!r}: its {where} is a start hold; a route needs its top hold out of reach of the start"
        )
    reach = straight_reach_m(model)
    data = mujoco.MjData(model)
    data.qpos[:] = start_qpos
    mujoco.mj_kinematics(model, data)
    for e in ("right_hand", "left_hand"):
        y, z, out = frame.face(data.xanchor[_root_joint(model, e)])
        gap = float(np.sqrt((hold.y_m - y) ** 2 + (hold.z_m - z) ** 2 + out**2))
        if gap <= REACH_FRACTION * reach[e]:
            raise RouteError(
                f"route {route.name!r}: its {where} is within reach of the start ({gap:.2f} m from the "
                f"{e.split('_')[0]} shoulder, reach {REACH_FRACTION * reach[e]:.2f} m); a route needs its top "
                "hold out of reach of the start"
            )
