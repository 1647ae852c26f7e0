#!/usr/bin/env bash
# Paper 001, Fig. 8: forward-pass success over 50 trials against each of the four rule-based
# opponents, curriculum (5 lessons) vs naive (all opponents from the start).
# Usage: learning/experiments/fig8_forward_pass.sh [RUNS_DIR] [MAX_STEPS]   (paper: 60 M steps)
set -euo pipefail
source "$(dirname "$0")/common.sh"
runs="${1:-$here/results/fig8}"
steps="${2:-}"
mkdir -p "$runs"
train "$here/learning/configs/forward_pass_discrete.yaml" "$runs/curriculum" "$steps"
train "$here/learning/configs/forward_pass_naive.yaml" "$runs/naive" "$steps"
for agent in curriculum naive; do
  summary="$runs/summary_$agent.csv"
  echo "opponent,success,blocked,missed_catch,lost,timeout" > "$summary"
  for opponent in oscillating tracking biased_random deceptive; do
    csv="$runs/eval_${agent}_$opponent.csv"
    "$foos" eval "$runs/$agent/policy.pb" --episodes 50 --seed 2000000 --lesson 4 \
      --opponent "$opponent" --threads 2 --csv "$csv" > "$runs/eval_${agent}_$opponent.txt"
    echo "$opponent,$(column_mean "$csv" success),$(column_mean "$csv" blocked),$(column_mean "$csv" missed_catch),$(column_mean "$csv" lost),$(column_mean "$csv" timeout)" >> "$summary"
  done
  cat "$summary"
done
"$foos" plot bars "$here/docs/fig8_forward_pass.png" --category opponent \
  --series "$runs/summary_curriculum.csv:curriculum:success" \
  --series "$runs/summary_naive.csv:naive:success" \
  --title "Forward pass: success rate over 50 trials per opponent" --ylabel "success rate"
