#!/bin/sh
# System packages that the test suite drives as real clients:
#   chromium  the studio's browser test (driven by PyPI playwright, executable_path=/usr/bin/chromium)
#   xvfb      a virtual display for `wallclimb view` (MuJoCo's desktop viewer)
#   blender   imports the exported BVH / glb in background mode (python3-numpy: its glTF importer needs it)
#   nodejs, npm  the Khronos glTF validator (npm gltf-validator, installed by tests/tools/)
# `make test` runs this when it runs as root and a package is missing; elsewhere the tests that need
# a package skip and print why. Safe to run again: it installs only what is missing.
set -eu
PACKAGES="chromium xvfb xauth blender python3-numpy nodejs npm"
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-system-deps: no apt-get; install $PACKAGES with your package manager" >&2
    exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
    echo "install-system-deps: not root; the browser / desktop / Blender tests will skip unless $PACKAGES are installed" >&2
    exit 0
fi
missing=""
for p in $PACKAGES; do
    # A command of that name counts too (npm ships inside nodesource's nodejs, which conflicts with Debian's npm).
    command -v "$p" >/dev/null 2>&1 || dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
    exit 0
fi
echo "install-system-deps: installing$missing (apt-get)" >&2
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing >/dev/null
echo "install-system-deps: done" >&2
