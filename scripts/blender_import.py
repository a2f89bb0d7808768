"""Import a wallclimb export into Blender (background mode), report what Blender read, render a still.

Run by Blender's own Python, not wallclimb's::

    blender --background --factory-startup --python scripts/blender_import.py -- \
        [--bvh climb.bvh] [--glb climb.glb] [--fbx climb.fbx] [--frames 0,30,60] [--report report.json] \
        [--render climb.png --frame 150 --size 800x600]

``--report`` writes, for each file imported, what Blender made of it: the armature (bone names, the
rest heads), the mesh skinned to it (vertex groups and how many vertices each holds), the other
objects, the animation's frame range, the scene's frame rate, and at each of ``--frames`` (the
export's frame numbers, counted from 0) every bone's head in the world, every empty's position (the
grip locators) and a sample of the skinned mesh's deformed vertices per vertex group.
``--render`` renders the skinned glb with the Workbench engine (material colours, studio light)
from a camera behind and beside the climber at ``--frame``.

Frame rate: the BVH importer sets the scene's rate from the file's ``Frame Time``; the FBX importer
from the file's time mode; the glTF importer keys its frames at the scene's rate, which this script
sets first from the frame rate the glb states in its ``asset.extras`` (``fps``; else ``--fps``).
Blender's frame 1 (BVH) or 0 (glTF, FBX) is the export's first frame.

Debian's Blender 3.4.1 runs on Python 3.11 and NumPy 1.24, which its bundled importers predate:
the BVH importer opens files in mode ``"rU"`` (removed in Python 3.11) and the glTF importer uses
``numpy.bool`` (removed in NumPy 1.24). The two shims below restore what they expect; Blender's
official builds do not need them (and are unaffected by them).
"""

from __future__ import annotations

import argparse
import builtins
import json
import struct
import sys

import numpy

if not hasattr(numpy, "bool"):  # glTF importer of Blender 3.4 on NumPy >= 1.24
    numpy.bool = bool  # type: ignore[attr-defined]

import bpy
from mathutils import Vector

SAMPLE_VERTICES = 24
"""Deformed vertices reported per vertex group and frame."""


def _open_without_u(file, mode="r", *args, **kwargs):
    return builtins.open(file, mode.replace("U", ""), *args, **kwargs)


def glb_extras(path: str) -> dict:
    """``asset.extras`` of a glb (its JSON chunk), ``{}`` if it has none."""
    with open(path, "rb") as f:
        magic, _, _ = struct.unpack("<4sII", f.read(12))
        length, kind = struct.unpack("<II", f.read(8))
        if magic != b"glTF" or kind != 0x4E4F534A:
            return {}
        doc = json.loads(f.read(length))
    return dict(doc.get("asset", {}).get("extras", {}))


def _clear() -> None:
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for action in list(bpy.data.actions):
        bpy.data.actions.remove(action)


def _frame_range() -> list[float]:
    ranges = [a.frame_range[:] for a in bpy.data.actions]
    return [min(r[0] for r in ranges), max(r[1] for r in ranges)] if ranges else [0.0, 0.0]


def _set_fps(fps: float) -> None:
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = round(fps), round(fps) / fps


def _armature_report(frames: list[int], first: int) -> dict:
    """The single armature and the meshes skinned to it, posed at each export frame (Blender frame = first + k)."""
    scene = bpy.context.scene
    arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    out: dict = {
        "armatures": [a.name for a in arms],
        "objects": sorted(o.name for o in bpy.data.objects),
        "mesh_objects": sorted(o.name for o in bpy.data.objects if o.type == "MESH"),
        "frame_range": _frame_range(),
        "fps": scene.render.fps / scene.render.fps_base,
        "scene_props": {k: scene[k] for k in scene.keys() if isinstance(scene[k], (int, float, str))},  # noqa: SIM118
    }
    if len(arms) != 1:
        return out
    arm = arms[0]
    out["bones"] = [b.name for b in arm.data.bones]
    out["rest_heads"] = {b.name: list(arm.matrix_world @ b.head_local) for b in arm.data.bones}
    skinned = [
        o
        for o in bpy.data.objects
        if o.type == "MESH" and any(m.type == "ARMATURE" and m.object == arm for m in o.modifiers)
    ]
    out["skinned_meshes"] = []
    for obj in skinned:
        counts = [0] * len(obj.vertex_groups)
        members: list[list[int]] = [[] for _ in obj.vertex_groups]
        for v in obj.data.vertices:
            for g in v.groups:
                if g.weight > 0.0:
                    counts[g.group] += 1
                    members[g.group].append(v.index)
        out["skinned_meshes"].append(
            {
                "name": obj.name,
                "vertices": len(obj.data.vertices),
                "materials": [m.name for m in obj.data.materials if m is not None],
                "uv_layers": len(obj.data.uv_layers),
                "vertex_groups": {vg.name: counts[vg.index] for vg in obj.vertex_groups},
                "_members": {vg.name: members[vg.index] for vg in obj.vertex_groups},
            }
        )
    poses = {}
    for k in frames:
        scene.frame_set(first + k)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        pose = {
            "heads": {b.name: list(arm.matrix_world @ b.head) for b in arm.pose.bones},
            "empties": {o.name: list(o.matrix_world.translation) for o in bpy.data.objects if o.type == "EMPTY"},
            "vertices": {},
        }
        for obj, info in zip(skinned, out["skinned_meshes"], strict=True):
            evaluated = obj.evaluated_get(depsgraph)
            mesh = evaluated.to_mesh()
            for group, idx in info["_members"].items():
                step = max(1, len(idx) // SAMPLE_VERTICES)
                pose["vertices"][group] = [list(evaluated.matrix_world @ mesh.vertices[i].co) for i in idx[::step]]
            evaluated.to_mesh_clear()
        poses[str(k)] = pose
    for info in out["skinned_meshes"]:
        del info["_members"]
    out["poses"] = poses
    return out


def import_bvh(path: str, frames: list[int]) -> dict:
    """Import a BVH as an armature (its own frame rate and range); report it (export frame k = Blender frame k + 1)."""
    import io_anim_bvh.import_bvh as importer

    importer.open = _open_without_u  # Python 3.11 removed mode "rU"
    _clear()
    bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
    return _armature_report(frames, first=1)


def import_glb(path: str, frames: list[int], fps: float) -> dict:
    """Import a glb at the frame rate it states (``asset.extras.fps``, else ``fps``); report it."""
    _clear()
    extras = glb_extras(path)
    _set_fps(float(extras.get("fps", fps)))
    bpy.ops.import_scene.gltf(filepath=path)
    report = _armature_report(frames, first=0)
    report["asset_extras"] = extras
    return report


def import_fbx(path: str, frames: list[int]) -> dict:
    """Import an FBX; report it (export frame k = Blender frame k + 1: the importer's Animation Offset is 1).

    The scene starts at Blender's default 24 fps, so the reported rate is the one the importer read
    from the file.
    """
    _clear()
    _set_fps(24.0)
    bpy.ops.import_scene.fbx(filepath=path, use_anim=True)
    return _armature_report(frames, first=1)


def render(path: str, out: str, frame: int, size: tuple[int, int], fps: float) -> None:
    """Render the imported glb at export ``frame`` with the Workbench engine into ``out`` (PNG)."""
    _clear()
    _set_fps(float(glb_extras(path).get("fps", fps)))
    bpy.ops.import_scene.gltf(filepath=path)
    scene = bpy.context.scene
    scene.frame_set(frame)
    arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    hips = next(b for b in arm.pose.bones if b.name in ("Hips", "pelvis"))
    target = arm.matrix_world @ hips.head + Vector((0.0, 0.0, 0.25))
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 35
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = target + Vector((-1.6, 2.9, 0.5))  # behind the climber (Blender +Y) and to their right
    cam.rotation_euler = (target - cam.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    shading = scene.display.shading
    shading.light = "STUDIO"
    shading.color_type = "MATERIAL"
    shading.show_shadows = True
    shading.show_cavity = True
    scene.view_settings.view_transform = "Standard"  # the geoms' colours as they are, not Filmic's
    scene.view_settings.exposure = 0.5  # Workbench's studio light is dim on these colours
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = out
    bpy.ops.render.render(write_still=True)


def main(argv: list[str]) -> None:
    p = argparse.ArgumentParser(prog="blender_import.py")
    p.add_argument("--bvh")
    p.add_argument("--glb")
    p.add_argument("--fbx")
    p.add_argument("--frames", default="", help="export frames to report poses at, comma-separated (from 0)")
    p.add_argument("--report")
    p.add_argument("--render")
    p.add_argument("--frame", type=int, default=0)
    p.add_argument("--size", default="960x720")
    p.add_argument("--fps", type=float, default=30.0, help="glTF frame rate when the glb does not state one")
    args = p.parse_args(argv)
    frames = [int(x) for x in args.frames.split(",") if x.strip()]
    report: dict = {"blender": bpy.app.version_string}
    if args.bvh:
        report["bvh"] = import_bvh(args.bvh, frames)
    if args.glb:
        report["glb"] = import_glb(args.glb, frames, args.fps)
    if args.fbx:
        report["fbx"] = import_fbx(args.fbx, frames)
    if args.report:
        with open(args.report, "w", encoding="utf-8") as f:
            json.dump(report, f, indent=1)
    if args.render:
        w, h = (int(x) for x in args.size.split("x"))
        render(args.glb, args.render, args.frame, (w, h), args.fps)


main(sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else [])
