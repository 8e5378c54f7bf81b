#!/usr/bin/env bash
# Re-renders the statistical golden-test references (tests/render/golden/*.exr) after an
# intended change of the images, then runs the tests against them. Look at the references
# (PNG previews are written beside them into build/test-scratch/golden-bless/) before
# committing. Usage: tools/bless-golden.sh [BUILD_DIR]   (default: build)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${1:-$ROOT/build}"
cmake --build "$BUILD" --target rime_render_tests rime
RIME_BLESS_GOLDEN=1 "$BUILD/bin/rime_render_tests" --gtest_filter='Render/Golden.*'
mkdir -p "$BUILD/test-scratch/golden-bless"
for exr in "$ROOT"/tests/render/golden/*.exr; do
    png="$BUILD/test-scratch/golden-bless/$(basename "${exr%.exr}").png"
    /usr/bin/convert "$exr" "$png" && echo "preview: $png"
done
"$BUILD/bin/rime_render_tests" --gtest_filter='Render/Golden.*:GoldenCompare.*'
