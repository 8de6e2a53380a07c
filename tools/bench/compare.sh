#!/usr/bin/env bash
# The anchors' side-by-side comparison (../shared/bench/compare.sh: CasADi-generated C,
# Pinocchio, the project's generated code, alternated ROUNDS times in one run) with the
# project's timing program tools/bench/main.rs in place of the anchors' generated/main.rs
# (the same method, plus the controller functions). Run from the project root after the
# anchors' casadi/build.sh and pinocchio/build.sh:
#   BENCH=../shared/bench bash tools/bench/compare.sh
# A development tool: nothing at build or test time runs it.
set -euo pipefail
BENCH="${BENCH:-../shared/bench}"
[ -f "$BENCH/compare.sh" ] || { echo "no anchors at $BENCH (set BENCH=DIR)" >&2; exit 1; }
W="$(mktemp -d)"; trap 'rm -rf "$W"' EXIT
# A copy of the anchors' folder beside a link to their robots (they read ../fixtures/urdf).
cp -r "$BENCH" "$W/bench"
ln -s "$(cd "$BENCH/../fixtures" && pwd)" "$W/fixtures"
cp tools/bench/main.rs "$W/bench/generated/main.rs"
bash "$W/bench/compare.sh"
