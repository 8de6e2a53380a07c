#!/usr/bin/env bash
# TALOS's regressors against half of TALOS (its URDF without the right leg, arm and
# gripper, generated the same way): the measurement behind docs/benchmarks.md's "Where
# the dense function's extra time goes". Times `regressor_nonzeros` and the dense
# `regressor` of both in one program (tools/bench/l2/main.rs), then counts each one's
# last-level cache misses per call under `valgrind --tool=cachegrind --cache-sim=yes`
# with this core's caches: 32 KB first level, the 512 KB 8-way second level as the last
# (L2="589824,9,64" for another size; cachegrind needs a power of two of sets).
#   bash tools/bench/l2.sh          (from the project root; needs python3 and valgrind)
# RUSTFLAGS_BENCH="-C target-cpu=native" builds for the CPU. A development tool: nothing
# at build or test time runs it.
set -euo pipefail
[ -d tests/fixtures/urdf ] || { echo "run from the project root (tests/fixtures/urdf not found)" >&2; exit 1; }
command -v valgrind > /dev/null || { echo "valgrind not found (Debian: apt install valgrind)" >&2; exit 1; }
HERE="$(cd "$(dirname "$0")" && pwd)"
# shellcheck source=crate.sh
. "$HERE/crate.sh"
W="${L2_DIR:-$(mktemp -d)}"; mkdir -p "$W/src"
URDF=tests/fixtures/urdf/talos_full_v2.urdf
python3 - "$URDF" "$W/talos_half.urdf" <<'PY'
import sys
import xml.etree.ElementTree as ET
tree = ET.parse(sys.argv[1])
root = tree.getroot()
joints = [e for e in root if e.tag == "joint"]
children = {}
for j in joints:
    children.setdefault(j.find("parent").get("link"), []).append(j.find("child").get("link"))
drop = set()
def subtree(link):
    drop.add(link)
    for c in children.get(link, []):
        subtree(c)
# Every subtree hanging from a joint named "right" whose parent link is not a right one.
for j in joints:
    if "right" in j.get("name") and "right" not in j.find("parent").get("link"):
        subtree(j.find("child").get("link"))
for e in list(root):
    if (e.tag == "link" and e.get("name") in drop) or (
        e.tag == "joint" and e.find("child").get("link") in drop
    ) or e.tag in ("transmission", "gazebo"):
        root.remove(e)
tree.write(sys.argv[2])
PY
cargo build --release -q -p figaroh-codegen
for x in full:"$URDF" half:"$W/talos_half.urdf"; do
  ./target/release/figaroh-codegen "${x#*:}" --free-flyer --module-name "${x%%:*}" \
    -o "$W/src/${x%%:*}.rs" --force 2>&1 | grep '^regressor_nonzeros:' | sed "s/^/${x%%:*} /"
done
cp "$HERE/l2/main.rs" "$W/src/main.rs"
cp "$HERE/states.rs" "$W/src/states.rs"
bench_manifest "$W" figaroh-l2
(cd "$W" && RUSTFLAGS="${RUSTFLAGS_BENCH:-}" cargo build --release -q)
"$W/target/release/figaroh-l2"
LL="${L2:-524288,8,64}"
echo "per call: last-level ($LL) misses (code lines, data lines, all), first-level code misses, instructions"
for f in nz dense half-nz half-dense; do
  valgrind --tool=cachegrind --cache-sim=yes --I1=32768,8,64 --D1=32768,8,64 --LL="$LL" \
    --cachegrind-out-file=/dev/null "$W/target/release/figaroh-l2" "$f" 2>&1 | python3 -c "
import re, sys
t = sys.stdin.read()
calls = int(re.search(r': (\d+) calls', t).group(1))
def n(label):
    m = re.search(label + r':\s+([\d,]+)', t)
    return int(m.group(1).replace(',', '')) / calls
print('%-11s %7.0f %7.0f %7.0f   %7.0f %9.0f' % ('$f', n('LLi misses'), n('LLd misses'), n('LL misses'), n('I1  misses'), n('I   refs')))
"
done
