"""USD export (``.usda`` text, or ``.usdc`` / ``.usd`` binary) through Pixar's ``usd-core`` (``pxr``).

Prim tree (``upAxis = Z`` as MuJoCo, ``metersPerUnit`` 1 or 0.01, ``timeCodesPerSecond = fps``)::

    /World                      default prim
      /Scene/<geom>             static geoms (wall, metre marks, holds) as Cube / Sphere / Capsule / Mesh
      /Climber/pelvis           Xform, time-sampled translate + orient (world pose)
        /torso                  Xform, time-sampled orient (and translate where the origin moves)
          /geom_<name>          the body's geoms, posed in the body's frame, with displayColor
          ...

Time code :math:`k` is frame :math:`k` (time :math:`t_\\text{start} + k/\\text{fps}` of the trajectory).
Each body prim's local transform is the pose relative to its parent body
(:func:`~wallclimb.outputs.export.motion.local_poses`), so USD's composed local-to-world transform
is MuJoCo's ``xpos`` / ``xquat`` (times the unit scale). MuJoCo 4.0.1's wheel carries no USD
exporter of its own, so the stage is written with ``pxr`` directly.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wallclimb.outputs.atomic import atomic_path
from wallclimb.outputs.export.geoms import Shape, body_shapes, static_shapes
from wallclimb.outputs.export.meshes import shape_mesh
from wallclimb.outputs.export.motion import ExportOptions, Motion, local_poses, translating


def _quat(q: np.ndarray) -> Any:
    from pxr import Gf

    return Gf.Quatd(float(q[0]), Gf.Vec3d(float(q[1]), float(q[2]), float(q[3])))


def _vec(v: np.ndarray) -> Any:
    from pxr import Gf

    return Gf.Vec3d(*(float(x) for x in v))


def _define_shape(stage: Any, model: Any, path: str, shape: Shape, scale: float) -> None:
    """A geom prim at ``path``: a USD primitive of the same shape, posed by its geom pose."""
    from pxr import UsdGeom, Vt

    r = shape.size * scale
    stretch = None
    if shape.kind == "sphere":
        prim: Any = UsdGeom.Sphere.Define(stage, path)
        prim.CreateRadiusAttr(float(r[0]))
    elif shape.kind == "ellipsoid":
        prim = UsdGeom.Sphere.Define(stage, path)
        prim.CreateRadiusAttr(1.0)
        stretch = r[:3]
    elif shape.kind == "capsule":
        prim = UsdGeom.Capsule.Define(stage, path)
        prim.CreateRadiusAttr(float(r[0]))
        prim.CreateHeightAttr(float(2.0 * r[1]))
        prim.CreateAxisAttr(UsdGeom.Tokens.z)
    elif shape.kind == "cylinder":
        prim = UsdGeom.Cylinder.Define(stage, path)
        prim.CreateRadiusAttr(float(r[0]))
        prim.CreateHeightAttr(float(2.0 * r[1]))
        prim.CreateAxisAttr(UsdGeom.Tokens.z)
    elif shape.kind == "box":
        prim = UsdGeom.Cube.Define(stage, path)
        prim.CreateSizeAttr(2.0)
        stretch = r[:3]
    else:
        vertices, _, faces = shape_mesh(model, shape)
        prim = UsdGeom.Mesh.Define(stage, path)
        prim.CreatePointsAttr(Vt.Vec3fArray.FromNumpy((vertices * scale).astype(np.float32)))
        prim.CreateFaceVertexCountsAttr(Vt.IntArray([3] * len(faces)))
        prim.CreateFaceVertexIndicesAttr(Vt.IntArray([int(i) for i in faces.reshape(-1)]))
    prim.AddTranslateOp().Set(_vec(shape.pos * scale))
    prim.AddOrientOp(UsdGeom.XformOp.PrecisionDouble).Set(_quat(shape.quat))
    if stretch is not None:
        prim.AddScaleOp().Set(_vec(stretch))
    prim.CreateDisplayColorAttr([_vec(shape.linear_rgba[:3])])
    if shape.rgba[3] < 1.0:
        prim.CreateDisplayOpacityAttr([float(shape.rgba[3])])


def _identifier(name: str) -> str:
    from pxr import Tf

    return str(Tf.MakeValidIdentifier(name))


def build_stage(motion: Motion, path: Path, options: ExportOptions) -> Any:
    """Create the ``Usd.Stage`` of ``motion`` at ``path`` (not yet saved)."""
    from pxr import Sdf, Usd, UsdGeom

    model, scale = motion.model, options.scale
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0 / scale)
    stage.SetTimeCodesPerSecond(motion.fps)
    stage.SetFramesPerSecond(motion.fps)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(motion.frames - 1)
    layer = stage.GetRootLayer()
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    world.GetPrim().SetMetadata(
        "comment",
        f"wallclimb climb: trajectory time {motion.times_s[0]:g}-{motion.times_s[-1]:g} s, {motion.fps:g} fps",
    )
    UsdGeom.Scope.Define(stage, "/World/Scene")
    for s in static_shapes(model):
        _define_shape(stage, model, f"/World/Scene/{_identifier(s.name)}", s, scale)
    UsdGeom.Scope.Define(stage, "/World/Climber")
    loc_pos, loc_quat = local_poses(motion)
    translates = translating(motion, loc_pos)
    paths: list[str] = []
    for i, body in enumerate(motion.bodies):
        parent = motion.parent_index(i)
        prim_path = f"{paths[parent] if parent >= 0 else '/World/Climber'}/{_identifier(motion.names[i])}"
        paths.append(prim_path)
        xform = UsdGeom.Xform.Define(stage, prim_path)
        translate = xform.AddTranslateOp()
        orient = xform.AddOrientOp(UsdGeom.XformOp.PrecisionDouble)
        moves = translates[i]
        orient_path, translate_path = orient.GetAttr().GetPath(), translate.GetAttr().GetPath()
        orient.Set(_quat(loc_quat[0, i]), Usd.TimeCode(0))  # authors the attributes' specs
        translate.Set(_vec(loc_pos[0, i] * scale), Usd.TimeCode(0) if moves else Usd.TimeCode.Default())
        with Sdf.ChangeBlock():  # the samples through Sdf, with one change notification: 3x faster
            for k in range(1, motion.frames):
                layer.SetTimeSample(orient_path, k, _quat(loc_quat[k, i]))
                if moves:
                    layer.SetTimeSample(translate_path, k, _vec(loc_pos[k, i] * scale))
        for s in body_shapes(model, body):
            _define_shape(stage, model, f"{prim_path}/{_identifier('geom_' + s.name)}", s, scale)
    return stage


def write_usd(motion: Motion, path: Path, options: ExportOptions) -> Path:
    """Write ``motion`` as a USD stage at ``path`` (atomically); return ``path``."""
    with atomic_path(path) as tmp:
        stage = build_stage(motion, tmp, options)
        stage.GetRootLayer().Save()
        del stage
    return path
