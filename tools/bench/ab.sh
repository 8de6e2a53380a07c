#!/usr/bin/env bash
# Two versions of one generated module timed against each other in one program
# (tools/bench/ab/main.rs): the measurement behind docs/benchmarks.md's "X / Y in one
# program" figures (right angles snapped or not, sin_cos batched or not, ...).
#   bash tools/bench/ab.sh A.rs B.rs      (two modules of one robot, made with --controller)
# Prints, per function, the median ratio time(B) / time(A) of 400 paired batches, three
# repeats. RUSTFLAGS_BENCH="-C target-cpu=native" builds both for the CPU. Every public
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
W="${AB_DIR:-$(mktemp -d)}"; mkdir -p "$W/src"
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
(cd "$W" && RUSTFLAGS="${RUSTFLAGS_BENCH:-}" cargo build --release -q)
"$W/target/release/figaroh-ab"
