#!/usr/bin/env bash
# Paper 001, Fig. 6: tick-tacks per episode over 500 evaluation episodes of a discrete agent and
# a PID (continuous) agent, same network (4 x 256) and step budget (15 M decision steps).
# Long: about 25 min per agent alone on this 2-core machine. Usage:
#   learning/experiments/fig6_tick_tack.sh [RUNS_DIR] [MAX_STEPS]
# Results: RUNS_DIR/{discrete,pid}/ (policy, checkpoints, CSV log), eval CSVs, docs/fig6_tick_tacks.png.
set -euo pipefail
source "$(dirname "$0")/common.sh"
runs="${1:-$here/results/fig6}"
steps="${2:-15000000}"
mkdir -p "$runs"
for agent in discrete pid; do
  train "$here/learning/configs/tick_tack_$agent.yaml" "$runs/$agent" "$steps"
  timed "$agent eval" "$foos" eval "$runs/$agent/policy.pb" --episodes 500 --seed 1000000 --threads 2 \
    --csv "$runs/eval_$agent.csv" | tee "$runs/eval_$agent.txt"
done
"$foos" plot dist "$here/docs/fig6_tick_tacks.png" \
  --series "$runs/eval_discrete.csv:discrete (ternary):tick_tacks" \
  --series "$runs/eval_pid.csv:continuous (PID targets):tick_tacks" \
  --title "Tick-tacks per episode, 500 episodes, 15 M training steps each" \
  --xlabel "tick-tacks in one episode (at most 500 decisions)" --ylabel "share of episodes"
