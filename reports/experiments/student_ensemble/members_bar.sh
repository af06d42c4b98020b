#!/bin/bash
# usage: members_bar.sh S SET   (the four members of ensemble S, one by one, as m<seed>; SET: B, eval5 or eval6)
# Writes bar_members_<SET>_E<S>/ here. A descriptive addendum to PREREGISTERED_FIVE.md, not one of its rules.
set -euo pipefail
cd "$(dirname "$0")/../../.." && source .venv/bin/activate  # from the repository root
HERE=reports/experiments/student_ensemble
s=$1; set_name=$2
case $set_name in
  B) terrain=data/terrain; seeds=30000,31000 ;;
  eval5) terrain=data/terrain_eval5; seeds=38000 ;;
  eval6) terrain=data/terrain_eval6; seeds=39000 ;;
  *) echo "members_bar.sh: SET must be B, eval5 or eval6, not '$set_name'" >&2; exit 2 ;;
esac
args=()
for j in 0 1 2 3; do
  seed=$((4 * s + j)); member=$HERE/members/seed$seed/model
  [ -d "$member" ] || { echo "members_bar.sh: ensemble E$s lacks its member $member" >&2; exit 2; }
  args+=(--student "m$seed=$member")
done
quadrl student-bar "${args[@]}" --out $HERE/bar_members_${set_name}_E$s \
  --eval-seeds $seeds --episodes 64 --params params.yaml --teacher data/teacher --terrain $terrain
