# The evaluation sets of PREREGISTERED_FIVE.md by name, and the members of ensemble S, for five.sh and members_bar.sh
# (sourced from the repository root): sets $terrain and $seeds for SET (B, eval5 or eval6) and $member_folders
# (members/seed<4S+j>/model, j = 0-3), or exits naming what is wrong, a machine of another floating-point platform
# than the pre-registered one (platform_avx512.json, the kind that trained members/ and judged E0-E3) included.
HERE=reports/experiments/student_ensemble
.venv/bin/python - "$HERE/platform_avx512.json" <<'PY' || exit 2
import sys
from pipeline.machine import describe, numeric_differences, read_description
differences = numeric_differences(read_description(sys.argv[1]), describe())
if differences is None or differences:
    sys.exit(f"this machine is not the platform of {sys.argv[1]} ({'; '.join(differences or ['nothing to compare'])}): "
             "PREREGISTERED_FIVE.md's bars run only there")
PY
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
