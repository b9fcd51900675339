#!/usr/bin/env bash
# The test suite on a built tree (.ci/setup installs the packages and builds): C++ (GoogleTest
# via ctest), Python (module and CLI) and headless Blender (bpy module). Exits non-zero on any
# failure, including a runner that ran no test.
#   bash tests/run_all.sh          every tier (CI)
#   bash tests/run_all.sh --fast   the fast tier: ctest -L unit, pytest -m "not real and not slow"
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
if [ ! -x build/polycube_tests ] || [ ! -x .venv/bin/python ]; then
  echo "run_all: no build/ or .venv: run 'bash .ci/setup' first" >&2
  exit 1
fi
ctest_tier=() pytest_tier=()
if [ "${1:-}" = "--fast" ]; then
  ctest_tier=(-L unit) pytest_tier=(-m "not real and not slow")
fi

status=0
echo "== C++ (GoogleTest)"
ctest --test-dir build --output-on-failure --no-tests=error -j "$(nproc 2>/dev/null || echo 2)" \
  "${ctest_tier[@]}" || status=1

# Two pytest processes: each suite has its own conftest (and the Blender one owns bpy).
# pytest exits 5 when it collected nothing: any non-zero exit is a failure here.
export POLYCUBE_BUILD_DIR="$root/build"
echo "== Python module and CLI (pytest)"
.venv/bin/python -m pytest -q "${pytest_tier[@]}" tests/python || status=1
echo "== Add-on in headless Blender (pytest, bpy module)"
.venv/bin/python -m pytest -q "${pytest_tier[@]}" tests/blender || status=1

exit "$status"
