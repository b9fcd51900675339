#!/usr/bin/env bash
# The whole test suite: set-up (packages, venv, build), then C++ (GoogleTest via ctest),
# Python (module and CLI) and headless Blender (bpy module) tests. Exits non-zero on any
# failure, including a runner that ran no test.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash .ci/setup || exit 1

status=0
echo "== C++ (GoogleTest)"
ctest --test-dir build --output-on-failure -j "$(nproc 2>/dev/null || echo 2)" || status=1

# Two pytest processes: each suite has its own conftest (and the Blender one owns bpy).
# pytest exits 5 when it collected nothing: any non-zero exit is a failure here.
export POLYCUBE_BUILD_DIR="$root/build"
echo "== Python module and CLI (pytest)"
.venv/bin/python -m pytest -q tests/python || status=1
echo "== Add-on in headless Blender (pytest, bpy module)"
.venv/bin/python -m pytest -q tests/blender || status=1

exit "$status"
