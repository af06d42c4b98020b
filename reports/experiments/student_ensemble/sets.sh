# The evaluation sets of PREREGISTERED_FIVE.md by name, and the members of ensemble S, for five.sh, members_bar.sh
# and avx2/probe.sh (sourced from the repository root): sets $terrain and $seeds for SET (B, eval5 or eval6) and
# $member_folders (members/seed<4S+j>/model, j = 0-3), or exits naming what is wrong.
HERE=reports/experiments/student_ensemble
case $2 in
  B) terrain=data/terrain; seeds=30000,31000 ;;
  eval5) terrain=data/terrain_eval5; seeds=38000 ;;
  eval6) terrain=data/terrain_eval6; seeds=39000 ;;
  *) echo "$(basename "$0"): SET must be B, eval5 or eval6, not '$2'" >&2; exit 2 ;;
esac
member_folders=()
for j in 0 1 2 3; do
  member=$HERE/members/seed$((4 * $1 + j))/model
  [ -d "$member" ] || { echo "$(basename "$0"): ensemble E$1 lacks its member $member" >&2; exit 2; }
  member_folders+=("$member")
done
