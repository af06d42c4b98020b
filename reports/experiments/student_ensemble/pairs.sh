#!/bin/bash
# usage: pairs.sh RECIPES OUT TERRAIN SEEDS   (all six pairs of each recipe's four members)
cd "$(dirname "$0")/../../.." && source .venv/bin/activate  # from the repository root
source reports/experiments/student_ensemble/members.sh
args=()
for r in $1; do for a in 0 1 2; do for b in 1 2 3; do [ $b -gt $a ] || continue
  args+=(--student "E$r$a$b=${M[$r$a]}+${M[$r$b]}")
done; done; done
echo "${args[@]}"
quadrl student-bar "${args[@]}" --out $2 --eval-seeds $4 --episodes 64 --params params.yaml --teacher data/teacher --terrain $3
