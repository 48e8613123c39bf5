#!/usr/bin/env bash
# The main job: set up, then run the paper's default scenario end to end and
# draw its figures. Outputs go to out/paper/ (override: OUT=dir).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh" "$here/build"
out="${OUT:-$here/out/paper}"
"$here/build/apps/aqueous/aqueous" run --config paper --out "$out" "$@"
/usr/bin/python3 "$here/scripts/figures.py" "$out"
echo "main job: outputs in $out (figures in $out/figures)"
