#!/bin/sh
# Imports plate.k, runs it and the hand-written plate_box.prm (both with probes.prm appended)
# and compares their outputs with compare.py.
#   sh examples/12_keyword_coupled/compare.sh [build/app/demfem] [output directory]
set -e
here=$(dirname "$0")
demfem=${1:-build/app/demfem}
out=${2:-output/12_keyword_coupled}
mkdir -p "$out/imported" "$out/box"
"$demfem" import "$here/plate.k" -o "$out/imported/plate.prm"
cat "$here/probes.prm" >> "$out/imported/plate.prm"
cat "$here/plate_box.prm" "$here/probes.prm" > "$out/box/plate_box.prm"
"$demfem" run "$out/imported/plate.prm" --output-dir "$out/imported" --quiet
"$demfem" run "$out/box/plate_box.prm" --output-dir "$out/box" --quiet
python3 "$here/compare.py" "$out/imported" "$out/box"
