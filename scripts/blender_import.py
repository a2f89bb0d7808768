"""Import a wallclimb export into Blender (background mode), report what Blender read, render a still.

Run by Blender's own Python, not wallclimb's::

    blender --background --factory-startup --python scripts/blender_import.py -- \
        [--bvh climb.bvh] [--glb climb.glb] [--fps 30] [--report report.json] [--render climb.png --frame 150]

``--report`` writes, for each file imported, what Blender made of it: bone / object names, the
animation's frame range, the scene's frame rate and the root's world position at the last frame.
``--render`` renders the imported glb with the Workbench engine (material colours, studio light),
from a camera beside and behind the climber at ``--frame``. Blender's frame 1 (BVH) or 0 (glTF) is
the export's first frame. The BVH importer sets the scene's frame rate from the file; the glTF
importer keys its frames at the scene's rate, which ``--fps`` sets first (the export's fps).

Debian's Blender 3.4.1 runs on Python 3.11 and NumPy 1.24, which its bundled importers predate:
the BVH importer opens files in mode ``"rU"`` (removed in Python 3.11) and the glTF importer uses
``numpy.bool`` (removed in NumPy 1.24). The two shims below restore what they expect; Blender's
official builds do not need them (and are unaffected by them).
"""

from __future__ import annotations

import argparse
import builtins
import json
import sys

import numpy

if not hasattr(numpy, "bool"):  # glTF importer of Blender 3.4 on NumPy >= 1.24
    numpy.bool = bool  # type: ignore[attr-defined]

import bpy
from mathutils import Vector


def _open_without_u(file, mode="r", *args, **kwargs):
    return builtins.open(file, mode.replace("U", ""), *args, **kwargs)


def _clear() -> None:
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    for action in list(bpy.data.actions):
        bpy.data.actions.remove(action)


def _frame_range() -> list[float]:
    ranges = [a.frame_range[:] for a in bpy.data.actions]
    return [min(r[0] for r in ranges), max(r[1] for r in ranges)] if ranges else [0.0, 0.0]


def import_bvh(path: str, root: str = "pelvis") -> dict:
    """Import a BVH as an armature; return its bones, frame range, fps and the root's last position."""
    import io_anim_bvh.import_bvh as importer

    importer.open = _open_without_u  # Python 3.11 removed mode "rU"
    _clear()
    bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True)
    arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    first, last = _frame_range()
    scene = bpy.context.scene
    scene.frame_set(round(last))
    head = arm.matrix_world @ arm.pose.bones[root].head
    return {
        "bones": [b.name for b in arm.data.bones],
        "frame_range": [first, last],
        "fps": scene.render.fps / scene.render.fps_base,
        "root_last_m": list(head),
    }


def import_glb(path: str, root: str = "pelvis") -> dict:
    """Import a glb; return its objects (mesh ones apart), frame range and the root's last position."""
    _clear()
    bpy.ops.import_scene.gltf(filepath=path)
    first, last = _frame_range()
    bpy.context.scene.frame_set(round(last))
    return {
        "objects": sorted(o.name for o in bpy.data.objects),
        "mesh_objects": sorted(o.name for o in bpy.data.objects if o.type == "MESH"),
        "frame_range": [first, last],
        "root_last_m": list(bpy.data.objects[root].matrix_world.translation),
    }


def render(path: str, out: str, frame: int, size: tuple[int, int], root: str = "pelvis") -> None:
    """Render the imported glb at ``frame`` with the Workbench engine into ``out`` (PNG)."""
    _clear()
    bpy.ops.import_scene.gltf(filepath=path)
    scene = bpy.context.scene
    scene.frame_set(frame)
    target = bpy.data.objects[root].matrix_world.translation + Vector((0.0, 0.0, 0.2))
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 35
    cam = bpy.data.objects.new("camera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = target + Vector((-3.2, -2.4, 0.6))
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
    p.add_argument("--report")
    p.add_argument("--render")
    p.add_argument("--frame", type=int, default=0)
    p.add_argument("--size", default="960x720")
    p.add_argument("--fps", type=int, default=30, help="scene frame rate, which the glTF importer keys frames at")
    args = p.parse_args(argv)
    bpy.context.scene.render.fps, bpy.context.scene.render.fps_base = args.fps, 1.0
    report: dict = {"blender": bpy.app.version_string}
    if args.bvh:
        report["bvh"] = import_bvh(args.bvh)
    if args.glb:
        report["glb"] = import_glb(args.glb)
    if args.report:
        with open(args.report, "w", encoding="utf-8") as f:
            json.dump(report, f, indent=1)
    if args.render:
        w, h = (int(x) for x in args.size.split("x"))
        render(args.glb, args.render, args.frame, (w, h))


main(sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else [])
