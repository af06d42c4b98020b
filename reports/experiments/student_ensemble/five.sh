#!/bin/bash
# usage: five.sh S SET   (S: 1-4, ensemble of seeds 4S..4S+3 in members/; SET: B, eval5 or eval6)
# Writes bar_five_<SET>_E<S>/ here; refuses an ensemble whose members are not all trained.
set -euo pipefail
cd "$(dirname "$0")/../../.." && source .venv/bin/activate  # from the repository root
HERE=reports/experiments/student_ensemble
s=$1; set_name=$2
case $set_name in
  B) terrain=data/terrain; seeds=30000,31000 ;;
  eval5) terrain=data/terrain_eval5; seeds=38000 ;;
  eval6) terrain=data/terrain_eval6; seeds=39000 ;;
  *) echo "five.sh: SET must be B, eval5 or eval6, not '$set_name'" >&2; exit 2 ;;
esac
folders=()
for j in 0 1 2 3; do
  member=$HERE/members/seed$((4 * s + j))/model
  [ -d "$member" ] || { echo "five.sh: ensemble E$s lacks its member $member" >&2; exit 2; }
  folders+=("$member")
done
quadrl student-bar --student "E$s=$(IFS=+; echo "${folders[*]}")" --out $HERE/bar_five_${set_name}_E$s \
  --eval-seeds $seeds --episodes 64 --params params.yaml --teacher data/teacher --terrain $terrain
