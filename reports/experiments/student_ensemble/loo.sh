#!/bin/bash
# usage: loo.sh RECIPES OUT TERRAIN SEEDS   (RECIPES: "n", "h" or "n h")
cd "$(dirname "$0")/../../.." && source .venv/bin/activate  # from the repository root
source reports/experiments/student_ensemble/members.sh
args=()
for r in $1; do for k in 0 1 2 3; do
  folders=(); for j in 0 1 2 3; do [ $j -ne $k ] && folders+=("${M[$r$j]}"); done
  args+=(--student "E$r-$k=$(IFS=+; echo "${folders[*]}")")
done; done
echo "${args[@]}"
quadrl student-bar "${args[@]}" --out $2 --eval-seeds $4 --episodes 64 --params params.yaml --teacher data/teacher --terrain $3
