#!/usr/bin/env bash
# The main job: installs what is missing, builds, runs the bundled example through headless
# Blender (bpy module) and writes out/demo.blend, out/demo.png and out/summary.json.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash .ci/setup
export POLYCUBE_BUILD_DIR="$root/build"
.venv/bin/python examples/demo.py --out "${1:-out}"
