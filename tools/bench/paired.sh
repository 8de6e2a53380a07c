#!/usr/bin/env bash
# Paired timing against the speed anchors: our generated functions, Pinocchio 4.1's and the
# CasADi-generated regressors linked into one program (tools/bench/paired/) and timed in
# alternating batches, so that each ratio compares two batches run microseconds apart. Use it
# beside compare.sh (the anchors' own method, whole programs in rounds): on a shared machine
# whose speed changes between runs, the paired ratios are the ones that do not move.
#   bash tools/bench/paired.sh ANCHORS_DIR     (after the anchors' casadi/build.sh and pinocchio/build.sh)
# RUSTFLAGS_BENCH="-C target-cpu=native" builds our code for the CPU, as the anchors are.
# ANCHOR_CFLAGS adds flags to the anchors' g++/gcc lines (objects kept apart per value), e.g.
# ANCHOR_CFLAGS=-ffp-contract=off: gcc fuses a*b+c into FMAs by default, which Rust's `core`
# cannot express (docs/benchmarks.md, "Fused multiply-add").
# TALOS_X4=1 also generates TALOS with --x4 (its four-state regressors, not in the shipped
# module: they would take its file's build over 60 s) into the program and times them.
# Prints the first run's table and the summary over RUNS runs; the JSON lines go to
# $FIGAROH_ANCHORS/paired.jsonl (paired-FLAGS.jsonl with ANCHOR_CFLAGS). Run from the project
# root. A development tool: nothing at build or test time runs it.
set -euo pipefail
ANCHORS_DIR="${1:-}"
[ -f "$ANCHORS_DIR/env.sh" ] || { echo "usage: bash tools/bench/paired.sh ANCHORS_DIR (the speed anchors' folder, with env.sh)" >&2; exit 1; }
[ -d tests/fixtures/urdf ] || { echo "run from the project root (tests/fixtures/urdf not found)" >&2; exit 1; }
PROJ="$(pwd)"; W="$(mktemp -d)"; trap 'rm -rf "$W"' EXIT
# The anchors' env.sh (their venv, include and library flags) reads ../fixtures/urdf beside it.
mkdir -p "$W/a"; cp "$ANCHORS_DIR/env.sh" "$W/a/env.sh"; ln -s "$PROJ/tests/fixtures" "$W/fixtures"
. "$W/a/env.sh" > /dev/null
[ -d "$ANCHORS/casadi" ] || echo "no CasADi regressors in $ANCHORS/casadi (their casadi/build.sh): Pinocchio only" >&2
# The anchors' objects, kept in $ANCHORS/paired-obj until anchors.cpp or a CasADi file changes
# (anchors.cpp takes g++ about 5 minutes).
XF="${ANCHOR_CFLAGS:-}"; SUF="${XF:+-$(printf %s "$XF" | tr -c 'A-Za-z0-9' _)}"
OBJ="$ANCHORS/paired-obj$SUF"; mkdir -p "$OBJ" "$W/crate/src"
if [ ! -f "$OBJ/anchors.o" ] || [ tools/bench/paired/anchors.cpp -nt "$OBJ/anchors.o" ]; then
  g++ -std=c++17 -O3 -DNDEBUG -march=native -DEIGEN_DONT_VECTORIZE -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MAX_STATIC_ALIGN_BYTES=16 $XF \
    "${PIN_DEFS[@]}" -c tools/bench/paired/anchors.cpp -o "$OBJ/anchors.o.tmp" && mv "$OBJ/anchors.o.tmp" "$OBJ/anchors.o"
fi
for c in "$ANCHORS"/casadi/*_regressor.c; do
  [ -f "$c" ] || continue
  o="$OBJ/$(basename "$c" .c).o"
  [ -f "$o" ] && [ "$o" -nt "$c" ] || gcc -O3 -march=native -DNDEBUG $XF -c "$c" -o "$o"
done
cp tools/bench/paired/paired.rs "$W/crate/src/main.rs"
cp tools/bench/states.rs "$W/crate/src/states.rs"
cat > "$W/crate/build.rs" <<'RS'
fn main() {
    println!("cargo:rerun-if-env-changed=FA_LINK_ARGS");
    for a in std::env::var("FA_LINK_ARGS").unwrap().split_whitespace() {
        println!("cargo:rustc-link-arg={a}");
    }
}
RS
# shellcheck source=crate.sh
. tools/bench/crate.sh
bench_manifest "$W/crate" figaroh-paired "figaroh-generated = { path = \"$PROJ/generated\" }"
FEATURES=""
if [ "${TALOS_X4:-}" = 1 ]; then
  cargo run --release -q -p figaroh-codegen -- tests/fixtures/urdf/talos_full_v2.urdf --free-flyer --x4 \
    --module-name talos_full_v2 -o "$W/crate/src/talos_x4.rs" --force > "$W/x4.log" 2>&1 \
    || { cat "$W/x4.log" >&2; exit 1; }
  printf '[features]\ntalos_x4 = []\n' >> "$W/crate/Cargo.toml"
  FEATURES="--features talos_x4"
fi
# The objects themselves, not an archive: the linker does not take an archive's member for the
# weak references anchors.cpp makes to the CasADi functions.
export FA_LINK_ARGS="$(echo "$OBJ"/*.o) ${PIN_LIBS[*]} -lstdc++ -lm"
# PAIRED_PLACEMENTS (default "0", the linker's placement): builds of our code with every
# function aligned to 2^n bytes (-align-all-functions=n), e.g. "4 5 6 7 8"; where the
# linker puts a function moved its time by up to 1.3x (docs/benchmarks.md, "Where a
# function sits"), so the summary over several placements is the one that does not depend
# on it. RUNS separate runs per build (default 5): the machine's speed changes over
# seconds to minutes, and our straight-line code slows more than the anchors' when it is
# slow, so one run's ratios depend on the state it met. The summary gives the median of
# the runs' paired ratios and their range.
LOG="$ANCHORS/paired$SUF.jsonl"; : > "$LOG"
FIRST=""
for n in ${PAIRED_PLACEMENTS:-0}; do
  TD="$ANCHORS/paired-target$SUF"; [ "$n" = 0 ] || TD="$TD-align$n"
  # shellcheck disable=SC2086
  (cd "$W/crate" && RUSTFLAGS="${RUSTFLAGS_BENCH:-} $(align_flags "$n")" cargo build --release -q $FEATURES --target-dir "$TD")
  for r in $(seq "${RUNS:-5}"); do
    echo "placement $n, run $r of ${RUNS:-5}" >&2
    "$TD/release/figaroh-paired" "$PROJ/tests/fixtures/urdf" 2>> "$LOG" > "$W/run-$n-$r.txt"
    FIRST="${FIRST:-$W/run-$n-$r.txt}"
  done
done
cat "$FIRST"
python3 - "$LOG" <<'PY'
import json, sys, statistics as st
acc = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    acc.setdefault((r["robot"], r["function"], r["anchor"]), []).append(r)
print(f"\nover {len(next(iter(acc.values())))} runs: the median of the runs' paired ratios (anchor / ours) [their range]; ns: the runs' medians")
print(f"{'robot':15s} {'function':34s} {'ours ns':>9s} {'anchor':10s} {'anchor ns':>9s} {'ratio':>7s}  range")
for (robot, fn, anchor), rs in acc.items():
    q = [x["paired_ratio"] for x in rs]
    print(f"{robot:15s} {fn:34s} {st.median(x['ours_ns'] for x in rs):9.1f} {anchor:10s} {st.median(x['anchor_ns'] for x in rs):9.1f} {st.median(q):6.2f}x  [{min(q):.2f}, {max(q):.2f}]")
PY
