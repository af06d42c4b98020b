#!/bin/bash
# usage: probe.sh [SET]   (PROBE.md: E0-E3 and E4x on SET = B (default), eval5 or eval6 on this machine, into
# bar_<SET>/ here; one `quadrl student-bar` call per set, so the teacher is evaluated once)
set -euo pipefail
cd "$(dirname "$0")/../../../.." && source .venv/bin/activate  # from the repository root
E=reports/experiments/student_ensemble
set_name=${1:-B}
join() { local IFS=+; echo "$*"; }
e0=(); for s in 0 1 2 3; do e0+=(reports/experiments/student_finetune_std/student_seed$s/model); done
args=(--student "E0=$(join "${e0[@]}")")
for s in 1 2 3; do
  source $E/sets.sh $s $set_name  # $terrain, $seeds and E<s>'s $member_folders
  args+=(--student "E$s=$(join "${member_folders[@]}")")
done
args+=(--student "E4x=$(join $E/members/seed16/model $E/members/seed17/model $E/members_avx2/seed18/model \
  $E/members_avx2/seed19/model)")
quadrl platform --out $E/avx2/platform.json
quadrl student-bar "${args[@]}" --out $E/avx2/bar_$set_name --eval-seeds $seeds --episodes 64 --params params.yaml \
  --teacher data/teacher --terrain $terrain
