"""The control tick's hot path in C, built at install and loaded with ctypes (no Python C API).

Everything else about the package is in pyproject.toml; setuptools reads the extension from here
because its pyproject ``ext-modules`` table is still marked experimental. The C reads MuJoCo's
``mjModel`` / ``mjData`` through MuJoCo's own headers, shipped in the ``mujoco-core`` wheel (a build
requirement, pinned like the run-time one); it calls MuJoCo's functions through pointers that the
binding takes from the loaded library, so it links against nothing but libm.
"""

import importlib.util
from pathlib import Path

from setuptools import Extension, setup

_spec = importlib.util.find_spec("mujoco")
if _spec is None or _spec.origin is None:
    raise SystemExit("building wallclimb needs MuJoCo's headers: the mujoco-core package (a build requirement)")
MUJOCO_INCLUDE = Path(_spec.origin).parent / "include"

setup(
    ext_modules=[
        Extension(
            "wallclimb.control._hotpath",
            sources=["src/wallclimb/control/_hotpath.c"],
            include_dirs=[str(MUJOCO_INCLUDE)],
            extra_compile_args=["-O3", "-ffp-contract=off"],
            libraries=["m"],
        )
    ]
)
