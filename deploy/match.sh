#!/usr/bin/env bash
# The main job: a simulated match, every service its own process on Fast DDS (simulator, two
# controls, a strong and a weak classic player, the referee, the recorder), in lockstep at full
# speed (--realtime for wall-clock pace), then the video of it.
# usage: deploy/match.sh [--realtime] [--set FIRST_TO=3 ...]   (OUT=dir to choose the output)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
foos=${FOOS:-$here/build/bin/foos}
out=${OUT:-$here/out}
table=table-1
mkdir -p "$out"
rm -f "$out/referee-$table.state"  # a new match, not the rest of an aborted one
"$foos" up "$here/deploy/clusters/match.yaml" --set "OUT=$out" --set "TABLE_ID=$table" "$@" | tee "$out/match.log"
recording=$out/match-$table.rec
"$foos" render "$recording" --video "$out/match.mp4" --png "$out/match.png"
echo
grep -o 'final score: .*' "$out/match.log" | tail -1 || echo "no final score: the match did not end (see $out/match.log)"
echo "recording: $recording"
echo "video:     $out/match.mp4"
echo "picture:   $out/match.png"
