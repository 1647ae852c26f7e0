#!/usr/bin/env bash
# Paper 001, Fig. 7: the dribble curriculum (3 lessons) against naive training on the last
# lesson: mean tick-tacks (within the requested pair) and dribbles per episode over training.
# Usage: learning/experiments/fig7_dribble.sh [RUNS_DIR] [MAX_STEPS]   (paper: 40 M steps)
set -euo pipefail
source "$(dirname "$0")/common.sh"
runs="${1:-$here/results/fig7}"
steps="${2:-}"
mkdir -p "$runs"
train "$here/learning/configs/dribble_discrete.yaml" "$runs/curriculum" "$steps"
train "$here/learning/configs/dribble_naive.yaml" "$runs/naive" "$steps"
for agent in curriculum naive; do
  timed "$agent eval" "$foos" eval "$runs/$agent/policy.pb" --episodes 200 --seed 1000000 \
    --lesson 2 --threads 2 --csv "$runs/eval_$agent.csv" | tee "$runs/eval_$agent.txt"
done
for m in target_tick_tacks dribbles; do
  "$foos" plot lines "$here/docs/fig7_$m.png" --x steps \
    --series "$runs/curriculum/progress.csv:curriculum:$m" \
    --series "$runs/naive/progress.csv:naive:$m" \
    --title "Dribble: $m per episode (mean of the last 100 episodes)" \
    --xlabel "decision steps" --ylabel "$m per episode"
done
