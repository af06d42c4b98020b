# Sourced from the repository root by five.sh and members_bar.sh: exits 2 unless this machine is the floating-point
# platform of platform_avx512.json (the kind that trained members/ and judged E0-E3; PREREGISTERED_FIVE.md).
.venv/bin/python - reports/experiments/student_ensemble/platform_avx512.json <<'PY' || exit 2
import sys
from pipeline.machine import describe, platform_mismatch, read_description
if problem := platform_mismatch(read_description(sys.argv[1]), describe()):
    sys.exit(f"{sys.argv[1]}: {problem}: PREREGISTERED_FIVE.md's bars run only there")
PY
