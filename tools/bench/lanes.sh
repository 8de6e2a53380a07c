#!/usr/bin/env bash
# How much of TALOS's traced arithmetic pairs across its mirrored limbs (two vector
# lanes), and whether LLVM vectorises such pairs written in safe `core` Rust: the
# measurements behind docs/benchmarks.md's "Mirrored limbs as two vector lanes".
#   bash tools/bench/lanes.sh [URDF]     (from the project root; TALOS by default)
# 1. tools/bench/lanes/main.rs traces the regressor, mass matrix and Coriolis matrix
#    through figaroh-codegen's public API and pairs their live operations (its doc says
#    how), with the URDF as written and with --snap-right-angles.
# 2. tools/bench/lanes/slp_probe.rs, compiled as the generated code is (release, no
#    target-cpu; RUSTFLAGS_BENCH="-C target-cpu=native" for the CPU): the packed and
#    scalar arithmetic instructions of one two-lane chain whose results go to adjacent
#    or to scattered places.
# A development tool: nothing at build or test time runs it.
set -euo pipefail
[ -d tests/fixtures/urdf ] || { echo "run from the project root (tests/fixtures/urdf not found)" >&2; exit 1; }
HERE="$(cd "$(dirname "$0")" && pwd)"
# shellcheck source=crate.sh
. "$HERE/crate.sh"
ROOT="$(pwd)"
W="${LANES_DIR:-$(mktemp -d)}"; mkdir -p "$W/src"
cp "$HERE/lanes/main.rs" "$W/src/main.rs"
bench_manifest "$W" figaroh-lanes "figaroh-codegen = { path = \"$ROOT/figaroh-codegen\" }"
(cd "$W" && cargo build --release -q)
"$W/target/release/figaroh-lanes" "${1:-tests/fixtures/urdf/talos_full_v2.urdf}"
echo "slp_probe.rs (rustc -O ${RUSTFLAGS_BENCH:-}): arithmetic instructions, packed / scalar"
# shellcheck disable=SC2086
rustc -O ${RUSTFLAGS_BENCH:-} --crate-type lib --emit asm -o "$W/slp_probe.s" "$HERE/lanes/slp_probe.rs"
for f in gather_adjacent gather_scatter; do
  body="$(awk -v f="$f" '$0 ~ "^"f":" {p=1; next} p && /^\.Lfunc_end/ {exit} p' "$W/slp_probe.s")"
  packed=$(grep -cE '\bv?(add|sub|mul)pd\b' <<< "$body" || true)
  scalar=$(grep -cE '\bv?(add|sub|mul)sd\b' <<< "$body" || true)
  echo "  $f: $packed packed, $scalar scalar"
done
