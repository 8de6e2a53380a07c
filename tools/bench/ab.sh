#!/usr/bin/env bash
# Two versions of one generated module timed against each other in one program
# (tools/bench/ab/main.rs): the measurement behind docs/benchmarks.md's "X / Y in one
# program" figures (right angles snapped or not, sin_cos batched or not, ...).
#   bash tools/bench/ab.sh A.rs B.rs      (two modules of one robot, made with --controller)
# Prints, per function, the ratio time(B) / time(A) over 640 paired batches at 64
# layouts (tools/bench/ab/main.rs), three repeats a run, and over AB_RUNS runs.
# RUSTFLAGS_BENCH="-C target-cpu=native" builds both for the CPU. Every public
# function is made #[inline(never)] in the copies (a library's are not inlined into its
# callers; inlined into the timing loop for one copy and not the other, the same code
# measured up to 2x apart), and both write one output buffer (two arrays measured one
# function up to 1.28x apart from itself); the same module against itself measures
# 0.99-1.01x. A development tool: nothing at build or test time runs it.
set -euo pipefail
[ $# -eq 2 ] && [ -f "$1" ] && [ -f "$2" ] || { echo "usage: bash tools/bench/ab.sh A.rs B.rs (two generated modules of one robot)" >&2; exit 1; }
HERE="$(cd "$(dirname "$0")" && pwd)"
# shellcheck source=crate.sh
. "$HERE/crate.sh"
W="${AB_DIR:-$(mktemp -d)}"; mkdir -p "$W/src"; rm -f "$W"/run-*.txt
for x in a:"$1" b:"$2"; do
  python3 - "${x#*:}" "$W/src/${x%%:*}.rs" <<'PY'
import sys
s = open(sys.argv[1]).read()
s = s.replace("\n#[inline]\npub fn ", "\npub fn ").replace("\npub fn ", "\n#[inline(never)]\npub fn ")
open(sys.argv[2], "w").write(s)
PY
done
cp "$HERE/ab/main.rs" "$W/src/main.rs"
cp "$HERE/states.rs" "$W/src/states.rs"
bench_manifest "$W" figaroh-ab
# The program built at several placements of its code (AB_PLACEMENTS, default "4 5 6 7
# 8": every function aligned to 2^n bytes, -align-all-functions=n): where the linker
# puts the functions moved one function's ratio by up to 1.3x between two builds that
# differed only in the timing code, and the same module against itself measured up to
# 1.24x at one placement (docs/benchmarks.md, "Where a function sits"). Each build is
# run AB_RUNS times (default 1), each a new process (ASLR). Per function: the median
# over the placements and runs of each run's ratio (the median of its repeats), and
# their range. AB_PLACEMENTS=0: one build, the linker's own placement, as before.
RUNS="${AB_RUNS:-1}"
PLACEMENTS="${AB_PLACEMENTS:-4 5 6 7 8}"
for n in $PLACEMENTS; do
  (cd "$W" && CARGO_TARGET_DIR="$W/target-$n" RUSTFLAGS="${RUSTFLAGS_BENCH:-} $(align_flags "$n")" cargo build --release -q)
  for i in $(seq 1 "$RUNS"); do
    "$W/target-$n/release/figaroh-ab" > "$W/run-$n-$i.txt"
  done
done
python3 - "$W" <<'PY'
import glob, statistics, sys
table = {}
runs = sorted(glob.glob(f"{sys.argv[1]}/run-*.txt"))
for path in runs:
    for line in open(path):
        f = line.split()
        if len(f) > 2 and f[1] == "B/A":
            table.setdefault(f[0], []).append(statistics.median(map(float, f[2:5])))
print(f"{'function':20} B/A median of {len(runs)} builds and runs  [range]")
for name, r in table.items():
    print(f"{name:20} {statistics.median(r):.3f}  [{min(r):.3f}, {max(r):.3f}]")
PY
