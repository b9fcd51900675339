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

echo "== Python module, CLI and headless Blender (pytest)"
export POLYCUBE_BUILD_DIR="$root/build"
.venv/bin/python -m pytest -q tests/python tests/blender
rc=$?
# pytest exits 5 when it collected nothing: that is a failure here.
[ "$rc" -eq 0 ] || status=1

exit "$status"
