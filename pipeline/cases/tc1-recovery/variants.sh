#!/bin/sh
# pipeline/cases/tc1-recovery/variants.sh: the enforcement variants of the TC1 recovery
# (issue 7) on one finished chain run: penalty_scale 1, 10, 100, each with and without
# augmented-Lagrangian passes, against the truth mid-surface (the case's own target,
# not remeshed) and against a remeshed target (finesse-target --remesh), reusing the
# chain's truth and forward results.  Prints one line per variant:
#   target scale AL  BLDM median [q25 q75]  distance median  |dE1| median  within_0.03  enforce wall s  AL passes
#
#   make BUILD=B BIN=B/bin RUNS=R CASE=pipeline/cases/tc1-recovery case
#   pipeline/cases/tc1-recovery/variants.sh B/bin R/tc1-recovery
set -e
BIN=${1:?usage: variants.sh BIN RUNDIR}
DIR=${2:?usage: variants.sh BIN RUNDIR}
V=$DIR/variants
mkdir -p "$V"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1} OPENBLAS_NUM_THREADS=1
P=$(sed -n 's/.*--set .loads.pressure=\([^ ]* MPa\).*/\1/p' "$DIR/logs/forward.log" | head -1)
"$BIN/finesse-target" "$DIR/truth.vtkhdf" -o "$V/target-remeshed.vtk" --remesh -q
row() { # name target result
    "$BIN/finesse-bldm" "$3" "$2" -o "$V/$1-bldm.vtkhdf" --json "$V/$1-bldm.json" -q
    "$BIN/finesse-strain" - "$3" --truth "$DIR/truth.vtkhdf" -o "$V/$1-strain.vtkhdf" --json "$V/$1-strain.json" -q
    /usr/bin/python3 - "$V/$1" "$3" <<'PY'
import json, sys
b = json.load(open(sys.argv[1] + "-bldm.json")); s = json.load(open(sys.argv[1] + "-strain.json"))
print("%-22s BLDM %.3g [%.3g %.3g]  dist %.3g  |dE1| %.3g  within_0.03 %.3f  E1 median %.4f" % (
    sys.argv[1].split("/")[-1], b["bldm"]["median"], b["bldm"]["q25"], b["bldm"]["q75"],
    b["distance"]["median"], s["error"]["median_abs"], s["error"]["within_0.03"], s["E1"]["median"]))
PY
}
row forward-only "$DIR/target.vtk" "$DIR/forward.vtkhdf"
for target in truth remeshed; do
    T=$DIR/target.vtk
    [ $target = remeshed ] && T=$V/target-remeshed.vtk
    for scale in 1 10 100; do
        for al in no yes; do
            name=$target-s$scale-al$al
            start=$(date +%s.%N)
            "$BIN/finesse-enforce" "$DIR/forward.vtkhdf" "$T" -c "$DIR/case.ini" -o "$V/$name.vtkhdf" \
                --set "loads.pressure=$P" --set enforce.penalty_scale=$scale --set enforce.augmented=$al \
                > "$V/$name.log" 2>&1 || { echo "$name: finesse-enforce failed: $(tail -1 "$V/$name.log")"; continue; }
            end=$(date +%s.%N)
            row "$name" "$T" "$V/$name.vtkhdf"
            echo "    enforce wall $(echo "$end - $start" | bc) s; $(grep -o 'enforced: .*' "$V/$name.log" | tail -1)"
        done
    done
done
