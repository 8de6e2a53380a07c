# Sourced by the timing scripts of tools/bench/ (ab.sh, l2.sh, lanes.sh, paired.sh): the
# throwaway crate each one builds its program in, outside the workspace, and the flags of
# a placement of its code (align_flags, below).
#   bench_manifest DIR NAME [DEPENDENCY_LINE ...]
# writes DIR/Cargo.toml: package NAME, the dependency lines given (such as
# 'figaroh-codegen = { path = "..." }'), one codegen unit in release (as the measured
# generated code is built), and an empty [workspace] so that cargo does not look for the
# project's.
bench_manifest() {
  local dir="$1" name="$2"
  shift 2
  {
    printf '[package]\nname = "%s"\nversion = "0.0.0"\nedition = "2021"\n' "$name"
    if [ $# -gt 0 ]; then
      echo "[dependencies]"
      printf '%s\n' "$@"
    fi
    printf '[profile.release]\ncodegen-units = 1\n[workspace]\n'
  } > "$dir/Cargo.toml"
}

# The RUSTFLAGS of placement n of ab.sh's and paired.sh's builds: every function aligned
# to 2^n bytes; nothing for 0 (the linker's own placement). See docs/benchmarks.md,
# "Where a function sits".
#   align_flags N
align_flags() {
  if [ "$1" = 0 ]; then echo ""; else echo "-C llvm-args=-align-all-functions=$1"; fi
}
