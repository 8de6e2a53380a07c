#!/usr/bin/env bash
# Coverage-guided fuzzing of the input readers (cargo fuzz, libFuzzer; nightly only).
#
#   tools/fuzz.sh [SECONDS] [TARGET...]   # default: 60 s each, every target
#   tools/fuzz.sh --brief                 # what .ci/run runs: 20 s each
#
# Seed corpora come from the repository's own files (models/, tests/fixtures/), copied
# into fuzz/corpus/<target>/ (not tracked); dictionaries are in fuzz/dict/. A crash
# leaves its input in fuzz/artifacts/<target>/: make it a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=60
if [[ "${1:-}" == "--brief" ]]; then secs=20; shift; elif [[ "${1:-}" =~ ^[0-9]+$ ]]; then secs=$1; shift; fi
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=(urdf project csv states candidates calibration_record tpose_markers)
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    echo "fuzz: skipped (needs the nightly toolchain and cargo-fuzz: cargo install cargo-fuzz)"
    exit 0
fi
seed() {
    local t=$1 d=fuzz/corpus/$1
    mkdir -p "$d"
    case $t in
        urdf) find models tests/fixtures/urdf -name '*.urdf' -size -200k -exec cp {} "$d/" \; ;;
        project) for f in models/*/*.yaml; do cp "$f" "$d/$(echo "$f" | tr / _)"; done ;;
        csv|calibration_record) for f in models/*/*.csv tests/fixtures/identification_truth/*.csv; do
                head -c 20000 "$f" > "$d/$(echo "$f" | tr / _)"; done ;;
        states) find tests/fixtures -maxdepth 1 -name '*.json' -size -200k -exec cp {} "$d/" \; ;;
        tpose_markers) for f in models/human/Calib0*.csv; do head -c 30000 "$f" > "$d/$(basename "$f")"; done ;;
        candidates) cp models/tiago/tiago_calibration_joint_configurations_500_pmb2_hey5.yaml "$d/" 2>/dev/null || true
                    head -c 5000 models/ur10/calibration.csv > "$d/ur10_calibration.csv" ;;
    esac
}
status=0
for t in "${targets[@]}"; do
    seed "$t"
    dict=()
    [[ -f fuzz/dict/$t.dict ]] && dict=(-dict="dict/$t.dict")
    echo "== fuzz $t (${secs}s)"
    # -s none: no AddressSanitizer. The readers the targets reach are safe Rust (the one
    # `unsafe` kernel, solve/qr.rs's AVX2 block, is not on their path), where ASan can
    # find nothing that bounds checks miss; without it the targets build in 4 min 18 s
    # instead of 6 min 37 s (2026-12-17). Debug assertions and overflow checks stay on
    # (cargo fuzz's default).
    if ! (cd fuzz && cargo +nightly fuzz run -s none "$t" "corpus/$t" -- -max_total_time="$secs" \
          -max_len=65536 -rss_limit_mb=4096 "${dict[@]}" 2>&1 \
          | grep -E "DONE|^Done|ERROR|SUMMARY|panicked|deadly|Test unit written|artifact_prefix"); then
        status=1
    fi
done
exit $status
