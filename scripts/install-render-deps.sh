#!/bin/sh
# System libraries for headless video rendering (wallclimb run / replay write climb.mp4 with
# MuJoCo's offscreen renderer). EGL is tried first, OSMesa second; install both for safety.
#   Debian / Ubuntu:  sudo scripts/install-render-deps.sh
#   Fedora:           sudo dnf install mesa-libEGL mesa-dri-drivers mesa-libOSMesa
# Python-side needs (mujoco, PyOpenGL, imageio-ffmpeg with its own ffmpeg + libx264) come with
# `pip install -e .`; nothing else is needed.
set -eu
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-render-deps: no apt-get; install Mesa's EGL (libEGL + DRI drivers) or OSMesa with your package manager" >&2
    exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    libegl1 libegl-mesa0 libgl1-mesa-dri libosmesa6
echo "install-render-deps: done; render with MUJOCO_GL=egl (default) or MUJOCO_GL=osmesa"
