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
# The sparse form against CasADi's regressor (CasADi times one function, with a dense output).
python3 - "${FIGAROH_ANCHORS:-${TMPDIR:-/tmp}/figaroh-anchors}/compare.jsonl" <<'PY'
import json, sys, statistics as st
acc = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    for k in ("regressor_ns", "regressor_nonzeros_ns"):
        if k in r:
            acc.setdefault((r["robot"], r["impl"], k), []).append(r[k])
for robot in sorted({k[0] for k in acc}):
    c, d, s = (acc.get((robot, i, k)) for i, k in (("casadi", "regressor_ns"), ("figaroh-rs", "regressor_ns"), ("figaroh-rs", "regressor_nonzeros_ns")))
    if c and d and s:
        c, d, s = st.median(c), st.median(d), st.median(s)
        print(f"{robot}: ours / CasADi's regressor: dense {d / c:.2f}, regressor_nonzeros {s / c:.2f} (CasADi {c:.1f} ns)")
PY
