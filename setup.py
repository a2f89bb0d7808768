"""The control tick's hot path in C, built at install and loaded with ctypes (no Python C API).

Everything else about the package is in pyproject.toml; setuptools reads the extension from here
because its pyproject ``ext-modules`` table is still marked experimental.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "wallclimb.control._hotpath",
            sources=["src/wallclimb/control/_hotpath.c"],
            extra_compile_args=["-O2"],
            libraries=["m"],
        )
    ]
)
