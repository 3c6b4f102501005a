#!/usr/bin/env bash
# Writes tests/ctest_costs.txt, the test times CTest schedules a fresh build's first run by, from
# the last full `ctest` run's log (build/Testing/Temporary/LastTest.log): every test that took a
# second or more, longest first, in CTestCostData.txt's format (name, runs, seconds; then ---).
# scripts/bootstrap.sh copies the file into a build folder that has no cost data of its own, so
# that `ctest -j` starts the longest tests first instead of in declaration order (a long test
# started last is the run's tail). Rerun after a full ctest when tests are added or change much.
#
#   scripts/test_costs.sh [BUILD_DIR]     # default build
set -euo pipefail
cd "$(dirname "$0")/.."
log=${1:-build}/Testing/Temporary/LastTest.log
[[ -f $log ]] || { echo "test_costs: no $log (run ctest first)" >&2; exit 2; }
/usr/bin/python3 - "$log" tests/ctest_costs.txt <<'PY'
import re, sys
log = open(sys.argv[1], errors="replace").read()
names = re.findall(r"^\d+/\d+ Test: (.+)$", log, re.M)
times = [float(t) for t in re.findall(r'^"?Test time = +([0-9.]+) sec', log, re.M)]
if len(names) != len(times) or len(names) < 100:
    print(f"test_costs: {sys.argv[1]} is not a full run ({len(names)} tests)", file=sys.stderr)
    sys.exit(2)
rows = sorted(((t, n) for t, n in zip(times, names) if t >= 1.0), reverse=True)
with open(sys.argv[2], "w") as f:
    f.writelines(f"{n} 1 {t:.1f}\n" for t, n in rows)
    f.write("---\n")
print(f"test_costs: {len(rows)} of {len(names)} tests took a second or more -> {sys.argv[2]}")
PY
