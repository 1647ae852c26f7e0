# Shared by the experiment scripts: paths and a timer.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
foos="${FOOS:-$here/build/bin/foos}"  # FOOS: another binary (a copy, while you rebuild)
timed() {  # LABEL COMMAND...: runs it and prints its wall time
  local label="$1" t0=$SECONDS
  shift
  "$@"
  echo "$label wall time $((SECONDS - t0)) s"
}
# train CONFIG OUT [MAX_STEPS]: trains, resuming when OUT holds a checkpoint.
train() {
  local resume=() steps=()
  [ -f "$2/checkpoint.pb" ] && resume=(--resume)
  [ -n "${3:-}" ] && steps=(--max-steps "$3")
  timed "training $(basename "$1")" "$foos" train "$1" --out "$2" -q "${resume[@]}" "${steps[@]}"
}
# column_mean CSV COLUMN [WHERE]: the mean of a numeric column, over the rows whose column WHERE
# is not 0 when given.
column_mean() {
  awk -F, -v c="$2" -v w="${3:-}" '
    NR == 1 { for (i = 1; i <= NF; ++i) { if ($i == c) k = i; if ($i == w) f = i }
              if (!k) { print "no column " c > "/dev/stderr"; exit 2 } next }
    !f || $f != 0 { s += $k; n++ }
    END { printf "%.4f", n ? s / n : 0 }' "$1"
}
