#!/bin/bash
# usage: members_bar.sh S SET   (the four members of ensemble S, one by one, as m<seed>; SET: B, eval5 or eval6)
# Writes bar_members_<SET>_E<S>/ here. A descriptive addendum to PREREGISTERED_FIVE.md, not one of its rules.
set -euo pipefail
cd "$(dirname "$0")/../../.." && source .venv/bin/activate  # from the repository root
source reports/experiments/student_ensemble/avx512_only.sh
source reports/experiments/student_ensemble/sets.sh "$1" "$2"
args=()
for j in 0 1 2 3; do args+=(--student "m$((4 * $1 + j))=${member_folders[$j]}"); done
quadrl student-bar "${args[@]}" --out $HERE/bar_members_$2_E$1 \
  --eval-seeds $seeds --episodes 64 --params params.yaml --teacher data/teacher --terrain $terrain
