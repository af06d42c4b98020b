#!/bin/bash
# usage: probe.sh   (PROBE.md: E0-E3 and E4x on B on this machine, into bar_B/ here)
set -euo pipefail
cd "$(dirname "$0")/../../../.." && source .venv/bin/activate  # from the repository root
E=reports/experiments/student_ensemble
join() { local IFS=+; echo "$*"; }
e0=(); for s in 0 1 2 3; do e0+=(reports/experiments/student_finetune_std/student_seed$s/model); done
args=(--student "E0=$(join "${e0[@]}")")
for s in 1 2 3; do
  members=(); for j in 0 1 2 3; do members+=($E/members/seed$((4 * s + j))/model); done
  args+=(--student "E$s=$(join "${members[@]}")")
done
args+=(--student "E4x=$(join $E/members/seed16/model $E/members/seed17/model $E/members_avx2/seed18/model \
  $E/members_avx2/seed19/model)")
quadrl platform --out $E/avx2/platform.json
quadrl student-bar "${args[@]}" --out $E/avx2/bar_B --eval-seeds 30000,31000 --episodes 64 --params params.yaml \
  --teacher data/teacher --terrain data/terrain
