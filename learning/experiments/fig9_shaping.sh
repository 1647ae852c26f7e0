#!/usr/bin/env bash
# Paper 001, Fig. 9: what reward shaping changes: mean rod speeds (passer, receiver; lateral,
# angular) and the ball's speed after the catch, shaped curriculum agent vs the unshaped one,
# 100 episodes each against all opponents; percentage change (negative = slower).
# Usage: learning/experiments/fig9_shaping.sh [RUNS_DIR] [MAX_STEPS]   (paper: 50 M steps)
# Reuses fig8's curriculum agent when RUNS_DIR/../fig8/curriculum exists.
set -euo pipefail
source "$(dirname "$0")/common.sh"
runs="${1:-$here/results/fig9}"
steps="${2:-}"
mkdir -p "$runs"
plain="$runs/../fig8/curriculum"
[ -f "$plain/policy.pb" ] || { plain="$runs/plain"; train "$here/learning/configs/forward_pass_discrete.yaml" "$plain" "$steps"; }
train "$here/learning/configs/forward_pass_shaped.yaml" "$runs/shaped" "$steps"
for agent in plain shaped; do
  policy="$runs/$agent/policy.pb"
  [ "$agent" = plain ] && policy="$plain/policy.pb"
  "$foos" eval "$policy" --episodes 100 --seed 3000000 --lesson 4 --threads 2 \
    --csv "$runs/eval_$agent.csv" | tee "$runs/eval_$agent.txt"
done
summary="$runs/summary.csv"
echo "metric,label,plain,shaped,change_percent" > "$summary"
for m in passer_lateral_speed_mps passer_angular_speed_radps receiver_lateral_speed_mps \
         receiver_angular_speed_radps ball_speed_after_catch_mps success; do
  where=""
  [ "$m" = ball_speed_after_catch_mps ] && where=success  # after a catch only
  a=$(column_mean "$runs/eval_plain.csv" "$m" $where)
  b=$(column_mean "$runs/eval_shaped.csv" "$m" $where)
  label=$(echo "$m" | sed -e 's/_mps$//' -e 's/_radps$//' -e 's/_speed//' -e 's/_after_catch/ after catch/' -e 's/_/ /g')
  echo "$m,$label,$a,$b,$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.1f", a != 0 ? 100 * (b - a) / a : 0 }')" >> "$summary"
done
cat "$summary"
"$foos" plot bars "$here/docs/fig9_shaping.png" --category label \
  --series "$summary:change with shaping (%):change_percent" \
  --title "Reward shaping: change of the mean speeds (100 episodes each)" --ylabel "change (%)"
