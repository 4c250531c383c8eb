#!/bin/sh
# Plans every case with both searches, then measures each plan against the
# collocation's minimum time (README.md of this folder). Run from the repository root:
#   sh scripts/collocation/run_all.sh [PLAN_DIR]
# Plans go to PLAN_DIR (default /tmp/collocation), the summaries next to them and
# (copies) into scripts/collocation/results/.
set -e
BIN=${SHIPLAND:-./target/release/shipland}
PY=${PYTHON:-.venv/bin/python}
OUT=${1:-/tmp/collocation}
HERE=scripts/collocation
mkdir -p "$OUT" "$HERE/results"
for f in models/planning/whole_approach_problem.ron \
         $HERE/formation_uav1_problem.ron \
         $HERE/formation_uav1_turnback_problem.ron; do
    b=$(basename "$f" .ron)
    "$BIN" plan "$f" --solver nelder-mead --out "$OUT/${b}_nm.json" > "$OUT/${b}_nm.txt" || true
    "$BIN" plan "$f" --solver hooke-jeeves --out "$OUT/${b}_hj.json" > "$OUT/${b}_hj.txt" || true
    # The planner's boundary conditions, each plan measured, both plans as guesses.
    "$PY" $HERE/min_time.py "$f" "$OUT/${b}_nm.json" --also-guess "$OUT/${b}_hj.json" --refine \
        --trajectory --out "$OUT/${b}_nm_collocation.json" | tee "$OUT/${b}_nm_collocation.txt"
    "$PY" $HERE/min_time.py "$f" "$OUT/${b}_hj.json" --also-guess "$OUT/${b}_nm.json" \
        --out "$OUT/${b}_hj_collocation.json" | tee "$OUT/${b}_hj_collocation.txt"
    # The other boundary conditions (for the README's discussion).
    for bc in trim minimal; do
        "$PY" $HERE/min_time.py "$f" "$OUT/${b}_nm.json" --also-guess "$OUT/${b}_hj.json" --bc $bc \
            --out "$OUT/${b}_nm_collocation_$bc.json" | tee "$OUT/${b}_nm_collocation_$bc.txt"
    done
    cp "$OUT/${b}"_*collocation*.txt "$OUT/${b}"_*collocation*.json "$HERE/results/"
done
