#!/usr/bin/env bash
# The dependency invariants of ARCHITECTURE.md, checked with `cargo tree` (run by .ci/run):
# - what figaroh-runtime links without its default features (a controller's view) has no
#   code emitter, no command-line or terminal crate, no plotting or font stack, and none
#   of syn/quote at all outside proc-macro crates (serde_derive, thiserror-impl, ...: they
#   run at compile time and are not linked);
# - even counting proc-macro crates, none of the compiler's (prettyplease, the `compiler`
#   feature of figaroh-codegen) or the binary's crates appear;
# - the default build has no font stack, no URDF crate, no XML parser but roxmltree and
#   no regex;
# - one nalgebra in the whole workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
fail=0
names() { cargo tree "$@" --prefix none --format '{p}' | awk '{print $1}' | sort -u; }

linked=$(names -p figaroh-runtime --no-default-features -e normal,no-proc-macro)
for c in syn quote prettyplease proc-macro2 clap indicatif plotters font-kit freetype freetype-sys yeslogic-fontconfig-sys figaroh-generated figaroh-lapack; do
  if grep -qx "$c" <<<"$linked"; then echo "check_deps: figaroh-runtime --no-default-features links $c"; fail=1; fi
done
all=$(names -p figaroh-runtime --no-default-features -e normal)
for c in prettyplease clap indicatif plotters font-kit freetype freetype-sys yeslogic-fontconfig-sys; do
  if grep -qx "$c" <<<"$all"; then echo "check_deps: figaroh-runtime --no-default-features depends on $c"; fail=1; fi
done
if cargo tree -p figaroh-runtime --no-default-features -e features --prefix none | grep -q 'figaroh-codegen feature "compiler"'; then
  echo "check_deps: figaroh-runtime turns on figaroh-codegen's compiler feature"; fail=1
fi
# The default build (the `figaroh` command) has no font stack either, and reads URDFs
# with roxmltree alone: no URDF crate, no second XML parser, no regex.
default=$(names -p figaroh-runtime -e normal)
for c in font-kit freetype freetype-sys yeslogic-fontconfig-sys prettyplease urdf-rs RustyXML serde-xml-rs xml-rs quick-xml regex; do
  if grep -qx "$c" <<<"$default"; then echo "check_deps: the figaroh command depends on $c"; fail=1; fi
done
n=$(cargo tree --workspace -e normal,build,dev --prefix none --format '{p}' | awk '$1=="nalgebra"{print $2}' | sort -u | wc -l)
if [ "$n" -ne 1 ]; then echo "check_deps: $n versions of nalgebra in the workspace"; fail=1; fi
[ $fail -eq 0 ] && echo "check_deps: dependency invariants hold"
exit $fail
