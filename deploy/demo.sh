#!/usr/bin/env bash
# The main job for now: plays every example scenario of sim2d and writes its video, CSV and final
# picture to out/. (The DDS match replaces it with the services issue.)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
foos=${FOOS:-$here/build/bin/foos}
out=${OUT_DIR:-$here/out}
mkdir -p "$out"
for scenario in "$here"/sim2d/scenarios/*.yaml; do
  name=$(basename "$scenario" .yaml)
  echo "== $name"
  "$foos" scenario "$scenario" --csv "$out/$name.csv" --video "$out/$name.mp4" --png "$out/$name.png"
done
echo "videos in $out/"
