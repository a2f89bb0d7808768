"""Frames of a recorded climb: the rebuilt scene posed from ``qpos``, seen by a camera that follows
the climber, effectors coloured by state, grips marked on the wall, and the text overlay.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from wallclimb.errors import WallclimbError
from wallclimb.model.figure import state_geoms
from wallclimb.outputs.overlay import draw_overlay
from wallclimb.outputs.palette import state_rgb
from wallclimb.outputs.timeline import Grip, grips
from wallclimb.outputs.trajectory import Trajectory, rebuild_model
from wallclimb.routes.geometry import WallFrame

_CHALK_RGBA = np.array([0.97, 0.97, 0.93, 0.85], dtype=np.float32)
_MAX_OLD_GRIPS = 300
_SHADOW_SIZE = 1024
"""Half the scene's 2048: software rendering is about 25 % faster and the shadow looks the same."""
_MSAA_SAMPLES = 0
"""No multisampling: with Mesa's software rasteriser 4x MSAA makes a frame about 4x slower, and
H.264 at 640x480 hides most of the aliasing."""


class RendererUnavailableError(WallclimbError):
    """MuJoCo's offscreen renderer cannot start (no usable OpenGL backend)."""


@dataclass(frozen=True)
class CameraSpec:
    """Free camera aimed at the (smoothed) whole-body centre of mass."""

    azimuth_deg: float = 30.0
    """30 deg: behind the climber (who faces +x) and to its right."""
    elevation_deg: float = -12.0
    """Looking slightly down."""
    distance_m: float = 3.6
    smoothing_s: float = 0.5
    """Width of the moving average applied to the camera's target."""


def camera_targets(traj: Trajectory, rows: np.ndarray, frame_dt_s: float, spec: CameraSpec) -> np.ndarray:
    """(F, 3) look-at points: the COM at each frame's sample, smoothed over ``spec.smoothing_s``."""
    com = np.asarray(traj.com_m[rows], dtype=float)
    win = max(1, round(spec.smoothing_s / max(frame_dt_s, 1e-9)))
    if win > 1 and len(com) > 1:
        k = np.ones(win) / win
        pad = np.pad(com, ((win // 2, win - 1 - win // 2), (0, 0)), mode="edge")
        com = np.stack([np.convolve(pad[:, i], k, mode="valid") for i in range(3)], axis=1)
    return com


class ClimbRenderer:
    """Renders frames of one trajectory at a fixed size."""

    def __init__(self, traj: Trajectory, width: int, height: int, camera: CameraSpec | None = None) -> None:
        """Rebuild the scene and start the offscreen renderer.

        Raises:
            TrajectoryFileError: The scene cannot be rebuilt.
            RendererUnavailableError: No OpenGL context could be created.
        """
        self.traj = traj
        self.width, self.height = width, height
        self.camera_spec = camera or CameraSpec()
        model = rebuild_model(traj)
        model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
        model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
        model.vis.quality.shadowsize = _SHADOW_SIZE
        model.vis.quality.offsamples = _MSAA_SAMPLES
        self.model = model
        self.data = mujoco.MjData(model)
        self._eff_geoms = [state_geoms(model, name) for name in traj.effector_names]
        for g in self._eff_geoms:
            model.geom_matid[g] = -1  # let geom_rgba show the state colour
        try:
            self.renderer = mujoco.Renderer(model, height, width)
        except Exception as exc:  # any backend failure means: no renderer here
            raise RendererUnavailableError(f"cannot start MuJoCo's renderer ({type(exc).__name__}: {exc})") from None
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0  # a second pass for a faint floor
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.azimuth = self.camera_spec.azimuth_deg
        self.camera.elevation = self.camera_spec.elevation_deg
        self.camera.distance = self.camera_spec.distance_m
        self.option = mujoco.MjvOption()
        self._grips: list[Grip] = grips(traj)
        self._grip_times = np.array([g.time_s for g in self._grips])
        wall = WallFrame(float(traj.metadata.get("wall_angle_deg", 0.0) or 0.0))
        self._normal = wall.normal  # out of the wall face
        self._on_wall = wall.disc_mat  # a disc's z axis onto the face's inward normal
        start = traj.summary.get("start_com_height_m")
        self._start_com_z = float(start) if start is not None else float(traj.com_m[0, 2])

    def close(self) -> None:
        """Free the OpenGL context."""
        self.renderer.close()

    def __enter__(self) -> ClimbRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def frame(self, row: int, lookat: np.ndarray | None = None, overlay: bool = True) -> np.ndarray:
        """RGB image (height, width, 3) uint8 of sample ``row``."""
        traj, m, d = self.traj, self.model, self.data
        d.qpos[:] = traj.qpos[row]
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        states = np.asarray(traj.state[row])
        for g, code in zip(self._eff_geoms, states, strict=True):
            m.geom_rgba[g, :3] = state_rgb(int(code))
            m.geom_rgba[g, 3] = 1.0
        self.camera.lookat[:] = traj.com_m[row] if lookat is None else lookat
        self.renderer.update_scene(d, self.camera, self.option)
        self._mark_grips(row, states)
        pixels = self.renderer.render()
        if not overlay:
            return pixels
        t = float(traj.time_s[row])
        return draw_overlay(
            pixels,
            title=traj.strategy,
            time_s=t,
            height_gain_m=float(traj.com_m[row, 2]) - self._start_com_z,
            effectors=traj.effector_names,
            states=[int(s) for s in states],
        )

    def _mark_grips(self, row: int, states: np.ndarray) -> None:
        """Chalk marks where grips were taken so far; a coloured disc under each grip held now."""
        scn = self.renderer.scene
        t = float(self.traj.time_s[row])
        n_past = int(np.searchsorted(self._grip_times, t, side="right"))
        for g in self._grips[max(0, n_past - _MAX_OLD_GRIPS) : n_past]:
            self._disc(scn, g.point_m, 0.022, _CHALK_RGBA)
        holding = np.asarray(self.traj.holding[row], dtype=bool)
        points = np.asarray(self.traj.grip_point_m[row])
        for i in np.flatnonzero(holding):
            p = points[i]
            if np.isfinite(p).all():
                rgba = np.array([*state_rgb(int(states[i])), 0.9], dtype=np.float32)
                self._disc(scn, p, 0.045, rgba)
        traj = self.traj
        if traj.target_hold is not None and traj.hold_pos_m is not None:  # route mode: each target hold
            for k, hold in enumerate(np.asarray(traj.target_hold[row]).tolist()):
                if hold >= 0:
                    rgba = np.array([*state_rgb(int(states[k])), 0.55], dtype=np.float32)
                    self._disc(scn, traj.hold_pos_m[hold], 0.09, rgba)

    def _disc(self, scn: mujoco.MjvScene, point: object, radius: float, rgba: np.ndarray) -> None:
        if scn.ngeom >= scn.maxgeom:
            return
        p = np.asarray(point, dtype=float)
        n = self._normal
        pos = p - float(p @ n) * n + 0.002 * n  # on the wall face, however far the site stood off it
        mujoco.mjv_initGeom(
            scn.geoms[scn.ngeom],
            mujoco.mjtGeom.mjGEOM_CYLINDER,
            np.array([radius, 0.0015, 0.0]),
            pos,
            self._on_wall,
            rgba,
        )
        scn.ngeom += 1
