"""FBX export: the skinned glb (:mod:`~wallclimb.outputs.export.gltf`) converted by Blender, headless.

FBX is a closed format without a maintained Python writer; Blender's bundled exporter
(``io_scene_fbx``) is the common free route. The glb is written to a temporary directory, then
``blender --background --factory-startup --python-expr SCRIPT`` imports it at the export's frame
rate and writes the FBX: one armature (the skeleton, no extra leaf bones), the mesh skinned to it,
the static scene and the grip locators (empties), the climb baked as one take over frames
``0 .. F-1`` at ``fps`` (``TimeMode`` / ``CustomFrameRate``), y-up with the climber facing +Z
(``UpAxis`` Y, ``FrontAxis`` Z: Blender's ``-Z`` forward / ``Y`` up export axes), in centimetres
(``UnitScaleFactor`` 1, lengths times 100: Blender's default unit scaling), which FBX readers turn
back into real size.

Blender is found as ``$WALLCLIMB_BLENDER`` or ``blender`` on ``PATH``; without it ``--format fbx``
stops with one line that says so (:func:`blender_executable`). Debian's Blender 3.4.1 needs the
``numpy.bool`` shim for its glTF importer (see scripts/blender_import.py).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from wallclimb.errors import ExportError
from wallclimb.outputs.atomic import atomic_path
from wallclimb.outputs.export.gltf import write_glb
from wallclimb.outputs.export.motion import ExportOptions, Motion

BLENDER_ENV = "WALLCLIMB_BLENDER"
BLENDER_HINT = (
    "install Blender (Debian/Ubuntu: apt-get install blender python3-numpy; or blender.org) or set "
    f"{BLENDER_ENV}=/path/to/blender; or export --format glb and convert it yourself"
)
TIMEOUT_S = 600.0

SCRIPT = r"""
import sys
import numpy
if not hasattr(numpy, "bool"):
    numpy.bool = bool
import bpy
glb, fbx, fps, frames = sys.argv[sys.argv.index("--") + 1:]
fps, frames = float(fps), int(frames)
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
scene = bpy.context.scene
scene.render.fps, scene.render.fps_base = round(fps), round(fps) / fps
bpy.ops.import_scene.gltf(filepath=glb)
scene.frame_start, scene.frame_end = 0, frames - 1
bpy.ops.export_scene.fbx(
    filepath=fbx,
    use_selection=False,
    object_types={"ARMATURE", "MESH", "EMPTY"},
    add_leaf_bones=False,
    bake_anim=True,
    bake_anim_use_all_bones=True,
    bake_anim_use_nla_strips=False,
    bake_anim_use_all_actions=False,
    bake_anim_force_startend_keying=True,
    bake_anim_step=1.0,
    bake_anim_simplify_factor=0.0,
    axis_forward="-Z",
    axis_up="Y",
    path_mode="AUTO",
)
print("wallclimb-fbx-ok")
"""


def blender_executable() -> str:
    """The Blender to convert with: ``$WALLCLIMB_BLENDER`` or ``blender`` on ``PATH``.

    Raises:
        ExportError: Neither is there (one line naming what is missing and how to get it).
    """
    configured = os.environ.get(BLENDER_ENV)
    if configured:
        if shutil.which(configured) is None:
            raise ExportError(f"--format fbx: {BLENDER_ENV}={configured} is not an executable Blender; {BLENDER_HINT}")
        return configured
    found = shutil.which("blender")
    if found is None:
        raise ExportError(f"--format fbx needs Blender (the `blender` command), which is not found; {BLENDER_HINT}")
    return found


def write_fbx(motion: Motion, path: Path, options: ExportOptions) -> Path:
    """Write ``motion`` as an FBX at ``path`` (atomically), through a glb and Blender; return ``path``.

    Raises:
        ExportError: No Blender, or Blender failed (its last output line is in the message).
    """
    blender = blender_executable()
    with tempfile.TemporaryDirectory(prefix="wallclimb-fbx-") as tmp:
        glb = write_glb(motion, Path(tmp) / "climb.glb", options)
        with atomic_path(path, suffix=".fbx") as out:
            argv = [blender, "--background", "--factory-startup", "--python-exit-code", "1"]
            argv += ["--python-expr", SCRIPT, "--", str(glb), str(out), repr(float(motion.fps)), str(motion.frames)]
            try:
                done = subprocess.run(argv, capture_output=True, text=True, timeout=TIMEOUT_S, check=False)
            except (OSError, subprocess.TimeoutExpired) as exc:
                raise ExportError(f"--format fbx: Blender ({blender}) did not run: {exc}") from None
            if done.returncode != 0 or "wallclimb-fbx-ok" not in done.stdout or not out.is_file():
                lines = [ln for ln in (done.stderr + done.stdout).splitlines() if ln.strip()]
                last = lines[-1].strip() if lines else f"exit status {done.returncode}"
                raise ExportError(f"--format fbx: Blender ({blender}) could not convert the glb: {last}")
    return path
