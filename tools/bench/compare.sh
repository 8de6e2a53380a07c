#!/usr/bin/env bash
# The speed anchors' side-by-side comparison (CasADi-generated C, Pinocchio, the project's
# generated code, alternated ROUNDS times in one run) with the project's timing program
# tools/bench/main.rs in place of the anchors' own (the same method, plus the controller
# functions). The anchors are not part of this repository: give their folder (the one with
# compare.sh, casadi/, pinocchio/, generated/, after their casadi/build.sh and
# pinocchio/build.sh). The robots come from this repository's tests/fixtures/urdf. Run
# from the project root:
#   bash tools/bench/compare.sh ANCHORS_DIR
# A development tool: nothing at build or test time runs it.
set -euo pipefail
ANCHORS_DIR="${1:-}"
[ -f "$ANCHORS_DIR/compare.sh" ] || { echo "usage: bash tools/bench/compare.sh ANCHORS_DIR (the speed anchors' folder, with compare.sh)" >&2; exit 1; }
[ -d tests/fixtures/urdf ] || { echo "run from the project root (tests/fixtures/urdf not found)" >&2; exit 1; }
W="$(mktemp -d)"; trap 'rm -rf "$W"' EXIT
# A copy of the anchors' folder beside our robots (their scripts read ../fixtures/urdf).
cp -r "$ANCHORS_DIR" "$W/bench"
ln -s "$(pwd)/tests/fixtures" "$W/fixtures"
cp tools/bench/main.rs "$W/bench/generated/main.rs"
bash "$W/bench/compare.sh"
