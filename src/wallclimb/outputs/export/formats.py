"""The export formats: their names, file suffixes, the optional library (or tool) each needs, and the writer."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from wallclimb.errors import ExportError
from wallclimb.outputs.export.motion import ExportOptions, Motion

INSTALL_HINT = "pip install 'wallclimb[export]'"


def _importable(module: str) -> bool:
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


@dataclass(frozen=True)
class ExportFormat:
    """One export format."""

    name: str
    """``--format`` value."""
    suffixes: tuple[str, ...]
    """File suffixes accepted for ``--out`` (the first is the default)."""
    run_file: str
    """File name ``wallclimb run --export`` writes."""
    modules: tuple[tuple[str, str], ...]
    """``(import name, PyPI distribution)`` of the libraries the writer needs."""
    description: str

    def check_available(self) -> None:
        """Raise :class:`ExportError` (one line, with the install command) if a needed library is missing."""
        missing = [dist for module, dist in self.modules if not _importable(module)]
        if missing:
            raise ExportError(
                f"--format {self.name} needs {', '.join(missing)}, which is not installed; "
                f"install the optional extra: {INSTALL_HINT}"
            )
        if self.name == "fbx":
            from wallclimb.outputs.export.fbx import blender_executable

            blender_executable()

    def writer(self) -> Callable[[Motion, Path, ExportOptions], Path]:
        """The function that writes this format (imported on demand)."""
        self.check_available()
        if self.name == "bvh":
            from wallclimb.outputs.export.bvh import write_bvh

            return write_bvh
        if self.name == "glb":
            from wallclimb.outputs.export.gltf import write_glb

            return write_glb
        if self.name == "fbx":
            from wallclimb.outputs.export.fbx import write_fbx

            return write_fbx
        from wallclimb.outputs.export.usd import write_usd

        return write_usd


FORMATS: dict[str, ExportFormat] = {
    f.name: f
    for f in (
        ExportFormat("bvh", (".bvh",), "climb.bvh", (), "BVH motion capture (skeleton + Euler channels, y-up)"),
        ExportFormat(
            "glb",
            (".glb",),
            "climb.glb",
            (("pygltflib", "pygltflib"), ("trimesh", "trimesh")),
            "glTF 2.0 binary (skinned character + joint animation, metres, y-up)",
        ),
        ExportFormat(
            "usd",
            (".usda", ".usdc", ".usd"),
            "climb.usda",
            (("pxr", "usd-core"),),
            "USD stage (UsdSkel skeleton, animation and skinned mesh, z-up)",
        ),
        ExportFormat(
            "fbx",
            (".fbx",),
            "climb.fbx",
            (("pygltflib", "pygltflib"), ("trimesh", "trimesh")),
            "FBX (the skinned glb converted by Blender, headless; needs the `blender` command)",
        ),
    )
}
"""The formats by ``--format`` name."""


def get_format(name: str) -> ExportFormat:
    """The format called ``name``.

    Raises:
        ExportError: Unknown name.
    """
    try:
        return FORMATS[name]
    except KeyError:
        raise ExportError(f"unknown export format {name!r}; allowed: {', '.join(FORMATS)}") from None


def format_for_suffix(path: Path) -> ExportFormat | None:
    """The format whose suffixes include ``path``'s, if any."""
    suffix = path.suffix.lower()
    return next((f for f in FORMATS.values() if suffix in f.suffixes), None)
