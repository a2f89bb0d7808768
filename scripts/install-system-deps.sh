#!/bin/sh
# System packages that the test suite drives as real clients:
#   chromium  the studio's browser test (driven by PyPI playwright, executable_path=/usr/bin/chromium)
#   xvfb      a virtual display for `wallclimb view` (MuJoCo's desktop viewer)
#   blender   imports the exported BVH / glb in background mode (python3-numpy: its glTF importer needs it)
#   nodejs, npm  the Khronos glTF validator (npm gltf-validator, installed by tests/tools/)
# `make test` runs this when it runs as root and a package is missing; elsewhere the tests that need
# a package skip and print why. Safe to run again: it installs only what is missing.
set -eu
# command:Debian-package pairs; a command already on PATH (however it was installed) is not reinstalled.
# "-" as the command: check the package itself (Blender's glTF importer needs Debian's python3-numpy).
NEEDS="chromium:chromium xvfb-run:xvfb xauth:xauth blender:blender -:python3-numpy node:nodejs npm:npm"
PACKAGES=$(for n in $NEEDS; do printf '%s ' "${n#*:}"; done)
if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-system-deps: no apt-get; install $PACKAGES with your package manager" >&2
    exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
    echo "install-system-deps: not root; the browser / desktop / Blender tests will skip unless $PACKAGES are installed" >&2
    exit 0
fi
missing=""
for n in $NEEDS; do
    cmd=${n%%:*}
    pkg=${n#*:}
    if [ "$cmd" = "-" ]; then
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing="$missing $pkg"
    else
        command -v "$cmd" >/dev/null 2>&1 || missing="$missing $pkg"
    fi
done
if [ -z "$missing" ]; then
    exit 0
fi
echo "install-system-deps: installing$missing (apt-get)" >&2
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing >/dev/null
echo "install-system-deps: done" >&2
