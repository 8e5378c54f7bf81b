#!/usr/bin/env bash
# The default scene, end to end: validate, run, inspect. Called by `make demo`.
set -euo pipefail
BUILD_DIR=${1:-build}
RIME="$BUILD_DIR/bin/rime"
SCENE=scenes/default.toml

"$RIME" check "$SCENE"
"$RIME" scatter "$SCENE"
"$RIME" info out/default/points.0001.vdb out/default/volume.0001.vdb
echo "rime: demo done: caches in out/default/ (open in Houdini/Blender, or: $RIME info FILE)"
