#!/bin/bash
# usage: five.sh S SET   (S: 1-4, ensemble of seeds 4S..4S+3 in members/; SET: B, eval5 or eval6)
# Writes bar_five_<SET>_E<S>/ here; refuses an ensemble whose members are not all trained.
set -euo pipefail
cd "$(dirname "$0")/../../.." && source .venv/bin/activate  # from the repository root
source reports/experiments/student_ensemble/avx512_only.sh
source reports/experiments/student_ensemble/sets.sh "$1" "$2"
quadrl student-bar --student "E$1=$(IFS=+; echo "${member_folders[*]}")" --out $HERE/bar_five_$2_E$1 \
  --eval-seeds $seeds --episodes 64 --params params.yaml --teacher data/teacher --terrain $terrain
