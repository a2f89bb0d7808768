"""USD export (``.usda`` text, or ``.usdc`` / ``.usd`` binary) through Pixar's ``usd-core`` (``pxr``).

Prim tree (``upAxis = Z`` as MuJoCo, ``metersPerUnit`` 1 or 0.01, ``timeCodesPerSecond = fps``)::

    /World                      default prim; customData: frame rate, range, skeleton (file_extras)
      /Looks/<material>         UsdShade materials, a UsdPreviewSurface each (the MuJoCo material's colour)
      /Scene/<geom>             static geoms (wall, metre marks, holds, floor) as Cube / Sphere / Capsule / Mesh
      /Climber                  SkelRoot
        /Skeleton               UsdSkel.Skeleton: the export skeleton (joints, bind and rest transforms)
        /Animation              UsdSkel.Animation: joint translations / rotations, time-sampled
        /Body                   one Mesh, skinned (jointIndices / jointWeights, rigid: weight 1 per vertex),
                                normals, st, a GeomSubset per material bound to its /Looks material
      /Contacts/<effector>      Xform at the grip point (else the effector's position), time-sampled, with
                                wallclimb:holding, wallclimb:heldHold, wallclimb:holdId, wallclimb:gripPoint

Time code :math:`k` is frame :math:`k` (time :math:`t_\\text{start} + k/\\text{fps}` of the trajectory).
UsdSkel composes the animation's joint-local transforms
(:meth:`~wallclimb.outputs.export.skeleton.Skeleton.local_poses`) into the bones' world poses, so
a joint on a body origin is MuJoCo's ``xpos`` (times the unit scale). MuJoCo's wheel carries no USD
exporter of its own, so the stage is written with ``pxr`` directly.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wallclimb.outputs.atomic import atomic_path
from wallclimb.outputs.export.geoms import Shape, static_shapes
from wallclimb.outputs.export.gltf import file_extras
from wallclimb.outputs.export.meshes import figure_parts, shape_mesh
from wallclimb.outputs.export.motion import ExportOptions, Motion
from wallclimb.outputs.export.skeleton import Skeleton, build_skeleton


def _quat(q: np.ndarray) -> Any:
    from pxr import Gf

    return Gf.Quatd(float(q[0]), Gf.Vec3d(float(q[1]), float(q[2]), float(q[3])))


def _vec(v: np.ndarray) -> Any:
    from pxr import Gf

    return Gf.Vec3d(*(float(x) for x in v))


class _Looks:
    """One UsdShade material (a UsdPreviewSurface) per MuJoCo material and colour, under /World/Looks."""

    def __init__(self, stage: Any) -> None:
        from pxr import UsdGeom

        self.stage = stage
        self.by_key: dict[tuple[str | float, ...], Any] = {}
        UsdGeom.Scope.Define(stage, "/World/Looks")

    def material(self, shape: Shape) -> Any:
        from pxr import Gf, Sdf, UsdShade

        colour = tuple(round(float(x), 4) for x in shape.linear_rgba)
        key: tuple[str | float, ...] = (shape.material, *colour)
        if key not in self.by_key:
            name = _identifier(shape.material or f"rgba{len(self.by_key)}")
            while self.stage.GetPrimAtPath(f"/World/Looks/{name}"):
                name += "_"
            mat = UsdShade.Material.Define(self.stage, f"/World/Looks/{name}")
            shader = UsdShade.Shader.Define(self.stage, f"/World/Looks/{name}/PreviewSurface")
            shader.CreateIdAttr("UsdPreviewSurface")
            shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(*colour[:3]))
            shader.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(0.8)
            shader.CreateInput("metallic", Sdf.ValueTypeNames.Float).Set(0.0)
            shader.CreateInput("opacity", Sdf.ValueTypeNames.Float).Set(float(colour[3]))
            mat.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
            self.by_key[key] = mat
        return self.by_key[key]

    def bind(self, prim: Any, shape: Shape) -> None:
        from pxr import UsdShade

        UsdShade.MaterialBindingAPI.Apply(prim).Bind(self.material(shape))


def _define_shape(stage: Any, model: Any, path: str, shape: Shape, scale: float, looks: _Looks) -> None:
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
    looks.bind(prim.GetPrim(), shape)


def _identifier(name: str) -> str:
    from pxr import Tf

    return str(Tf.MakeValidIdentifier(name))


def _matrix(rotation: np.ndarray | None, translation: np.ndarray) -> Any:
    """A USD (row-vector) matrix of a rotation quaternion (``None``: identity) and a translation."""
    from pxr import Gf

    m = Gf.Matrix4d(1.0)
    if rotation is not None:
        m.SetRotateOnly(_quat(rotation))
    m.SetTranslateOnly(_vec(translation))
    return m


def _joint_paths(skeleton: Skeleton) -> list[str]:
    paths: list[str] = []
    for bone in skeleton.bones:
        name = _identifier(bone.name)
        paths.append(f"{paths[bone.parent]}/{name}" if bone.parent >= 0 else name)
    return paths


def _define_climber(stage: Any, motion: Motion, skeleton: Skeleton, scale: float, looks: _Looks) -> None:
    """SkelRoot /World/Climber: Skeleton, Animation (time-sampled) and the skinned mesh Body."""
    from pxr import Gf, Sdf, UsdGeom, UsdShade, UsdSkel, Vt

    root = UsdSkel.Root.Define(stage, "/World/Climber")
    skel = UsdSkel.Skeleton.Define(stage, "/World/Climber/Skeleton")
    joints = _joint_paths(skeleton)
    skel.CreateJointsAttr(joints)
    skel.CreateJointNamesAttr([b.name for b in skeleton.bones])
    offsets = skeleton.rest_offsets_m() * scale
    skel.CreateBindTransformsAttr(Vt.Matrix4dArray([_matrix(None, b.rest_m * scale) for b in skeleton.bones]))
    skel.CreateRestTransformsAttr(Vt.Matrix4dArray([_matrix(None, o) for o in offsets]))
    anim = UsdSkel.Animation.Define(stage, "/World/Climber/Animation")
    anim.CreateJointsAttr(joints)
    loc_pos, loc_quat = skeleton.local_poses(motion)
    translations, rotations = anim.CreateTranslationsAttr(), anim.CreateRotationsAttr()
    anim.CreateScalesAttr(Vt.Vec3hArray([Gf.Vec3h(1.0, 1.0, 1.0)] * len(joints)))
    with Sdf.ChangeBlock():
        for k in range(motion.frames):
            translations.Set(Vt.Vec3fArray.FromNumpy((loc_pos[k] * scale).astype(np.float32)), k)
            q = loc_quat[k]
            rotations.Set(
                Vt.QuatfArray([Gf.Quatf(float(w), Gf.Vec3f(float(x), float(y), float(z))) for w, x, y, z in q]), k
            )
    UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])

    parts = figure_parts(motion, skeleton)
    mesh = UsdGeom.Mesh.Define(stage, "/World/Climber/Body")
    points, normals, uvs, faces, bones, owners = [], [], [], [], [], []
    base = 0
    for i, (_shape, v, n, uv, f, bone) in enumerate(parts):
        points.append(v)
        normals.append(n / np.linalg.norm(n, axis=1, keepdims=True))
        uvs.append(uv)
        faces.append(f + base)
        bones.append(bone)
        owners.append(np.full(len(f), i))
        base += len(v)
    all_faces = np.concatenate(faces)
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy((np.concatenate(points) * scale).astype(np.float32)))
    mesh.CreateNormalsAttr(Vt.Vec3fArray.FromNumpy(np.concatenate(normals).astype(np.float32)))
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray([3] * len(all_faces)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(all_faces.reshape(-1).astype(np.int32)))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    st = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.vertex)
    st.Set(Vt.Vec2fArray.FromNumpy(np.concatenate(uvs).astype(np.float32)))
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
    binding.CreateJointIndicesPrimvar(False, 1).Set(Vt.IntArray.FromNumpy(np.concatenate(bones).astype(np.int32)))
    binding.CreateJointWeightsPrimvar(False, 1).Set(Vt.FloatArray.FromNumpy(np.ones(base, dtype=np.float32)))
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))
    owner = np.concatenate(owners)
    by_material: dict[str, list[int]] = {}
    for i, (shape, *_rest) in enumerate(parts):
        by_material.setdefault(looks.material(shape).GetPath().pathString, []).append(i)
    for path, members in by_material.items():
        subset = UsdGeom.Subset.CreateGeomSubset(
            mesh,
            path.rsplit("/", 1)[-1],
            UsdGeom.Tokens.face,
            Vt.IntArray.FromNumpy(np.flatnonzero(np.isin(owner, members)).astype(np.int32)),
            UsdShade.Tokens.materialBind,
        )
        UsdShade.MaterialBindingAPI.Apply(subset.GetPrim()).Bind(UsdShade.Material(stage.GetPrimAtPath(path)))
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim())
    del root


def _define_contacts(stage: Any, motion: Motion, scale: float) -> None:
    """/World/Contacts/<effector>: the grip point per frame and what is held, as attributes for IK targets."""
    from pxr import Sdf, UsdGeom

    contacts = motion.contacts
    if contacts is None:
        return
    UsdGeom.Scope.Define(stage, "/World/Contacts")
    for e, name in enumerate(contacts.effector_names):
        xform = UsdGeom.Xform.Define(stage, f"/World/Contacts/{_identifier(name)}")
        prim = xform.GetPrim()
        translate = xform.AddTranslateOp()
        holding = prim.CreateAttribute("wallclimb:holding", Sdf.ValueTypeNames.Bool)
        held = prim.CreateAttribute("wallclimb:heldHold", Sdf.ValueTypeNames.Int)
        hold_id = prim.CreateAttribute("wallclimb:holdId", Sdf.ValueTypeNames.String)
        grip = prim.CreateAttribute("wallclimb:gripPoint", Sdf.ValueTypeNames.Point3d)
        prim.CreateAttribute("wallclimb:effector", Sdf.ValueTypeNames.String).Set(name)
        with Sdf.ChangeBlock():
            for k in range(motion.frames):
                on = bool(contacts.holding[k, e])
                point = contacts.grip_point_m[k, e] if on else contacts.effector_pos_m[k, e]
                translate.Set(_vec(point * scale), k)
                holding.Set(on, k)
                held.Set(int(contacts.held_hold[k, e]), k)
                hold_id.Set(contacts.hold_id(k, e) or "", k)
                grip.Set(_vec(contacts.grip_point_m[k, e] * scale), k)


def build_stage(motion: Motion, path: Path, options: ExportOptions) -> Any:
    """Create the ``Usd.Stage`` of ``motion`` at ``path`` (not yet saved)."""
    from pxr import Usd, UsdGeom

    model, scale = motion.model, options.scale
    skeleton = build_skeleton(motion, options)
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0 / scale)
    stage.SetTimeCodesPerSecond(motion.fps)
    stage.SetFramesPerSecond(motion.fps)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(motion.frames - 1)
    world = UsdGeom.Xform.Define(stage, "/World")
    stage.SetDefaultPrim(world.GetPrim())
    world.GetPrim().SetCustomData({f"wallclimb:{k}": v for k, v in file_extras(motion, skeleton, options).items()})
    world.GetPrim().SetMetadata(
        "comment",
        f"wallclimb climb: trajectory time {motion.times_s[0]:g}-{motion.times_s[-1]:g} s, {motion.fps:g} fps, "
        f"frames 0-{motion.frames - 1}",
    )
    looks = _Looks(stage)
    UsdGeom.Scope.Define(stage, "/World/Scene")
    for s in static_shapes(model):
        _define_shape(stage, model, f"/World/Scene/{_identifier(s.name)}", s, scale, looks)
    _define_climber(stage, motion, skeleton, scale, looks)
    _define_contacts(stage, motion, scale)
    return stage


def write_usd(motion: Motion, path: Path, options: ExportOptions) -> Path:
    """Write ``motion`` as a USD stage at ``path`` (atomically); return ``path``."""
    with atomic_path(path) as tmp:
        stage = build_stage(motion, tmp, options)
        stage.GetRootLayer().Save()
        del stage
    return path
