#!/bin/bash
# usage: loo.sh RECIPES OUT TERRAIN SEEDS   (RECIPES: "n", "h" or "n h")
cd /work/main && source .venv/bin/activate
S=reports/experiments/student_finetune_std; H=reports/experiments/student_finetune_hills
declare -A M
M[n0]=$S/student_seed0/model; M[n1]=$S/student_seed1/model; M[n2]=$S/student_seed2/model; M[n3]=$S/student_seed3/model
M[h0]=$H/student_seed0/model; M[h1]=$H/avx512/student_seed1/model; M[h2]=$H/avx512/student_seed2/model; M[h3]=$H/student_seed3/model
args=()
for r in $1; do for k in 0 1 2 3; do
  folders=(); for j in 0 1 2 3; do [ $j -ne $k ] && folders+=("${M[$r$j]}"); done
  args+=(--student "E$r-$k=$(IFS=+; echo "${folders[*]}")")
done; done
echo "${args[@]}"
quadrl student-bar "${args[@]}" --out $2 --eval-seeds $4 --episodes 64 --params params.yaml --teacher data/teacher --terrain $3
