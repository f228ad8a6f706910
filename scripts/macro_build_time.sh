#!/usr/bin/env bash
# What derive!() adds to a user's build, measured on crates OUTSIDE this
# workspace that depend on gyrodyn-codegen by path (as a user's would):
#   1. clean build of a user crate calling derive!() (includes compiling the
#      proc-macro and its dependencies), vs. the same crate with the
#      generated code include!()d instead (no macro);
#   2. rebuild after the spec changes (re-expansion), with the proc-macro
#      and its dependencies built at opt-level 0 (cargo's dev default), all
#      of them at 3 ([profile.dev.build-override] opt-level = 3), or only
#      gyrodyn's own crates and num-bigint at 3 ([profile.dev.package.*]).
# Usage: scripts/macro_build_time.sh [spec ...]   (default: single_gyro five_gyro)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
specs=("${@:-single_gyro five_gyro}")
[ $# -eq 0 ] && specs=(single_gyro five_gyro)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cargo build -q --release -p gyrodyn --manifest-path "$root/Cargo.toml"
now() { date +%s.%N; }
elapsed() { echo "$(now) - $1" | bc; }

make_crate() { # dir spec kind(opt0|opt3|include)
  local dir=$1 spec=$2 kind=$3
  mkdir -p "$dir/src"
  cp "$root/specs/$spec.yaml" "$dir/layout.yaml"
  {
    echo "[package]"; echo "name = \"user_${kind//-/_}\""; echo "version = \"0.1.0\""; echo "edition = \"2024\""
    echo "[workspace]"
    if [ "$kind" = include ]; then echo "[dependencies]"; else echo "[dependencies]"; echo "gyrodyn-codegen = { path = \"$root/codegen\" }"; fi
    if [ "$kind" = opt3 ]; then printf '[profile.dev.build-override]\nopt-level = 3\n'; fi
    if [ "$kind" = opt3-gyrodyn ]; then
      for p in gyrodyn-deriver gyrodyn-emit num-bigint; do printf '[profile.dev.package.%s]\nopt-level = 3\n' "$p"; done
    fi
  } > "$dir/Cargo.toml"
  if [ "$kind" = include ]; then
    "$root/target/release/gyrodyn" emit "$dir/layout.yaml" > "$dir/src/gen.rs"
    printf 'mod m { include!("gen.rs"); }\nfn main() { let t = m::Model::default().inverse_dynamics(&[0.1; m::DOF], &[0.2; m::DOF], &[0.3; m::DOF]); println!("{:?}", t[0]); }\n' > "$dir/src/main.rs"
  else
    printf 'mod m { gyrodyn_codegen::derive!("layout.yaml"); }\nfn main() { let t = m::Model::default().inverse_dynamics(&[0.1; m::DOF], &[0.2; m::DOF], &[0.3; m::DOF]); println!("{:?}", t[0]); }\n' > "$dir/src/main.rs"
  fi
}

printf '| spec | variant | clean build (s) | rebuild after spec change (s) |\n|---|---|---|---|\n'
for spec in "${specs[@]}"; do
  for kind in include opt0 opt3 opt3-gyrodyn; do
    dir="$work/$spec-$kind"
    make_crate "$dir" "$spec" "$kind"
    t=$(now); (cd "$dir" && CARGO_TARGET_DIR="$dir/target" cargo build -q); clean=$(elapsed "$t")
    # Rebuild after a change to the spec (for include: after regenerating the code).
    sleep 1; echo "# touched" >> "$dir/layout.yaml"
    if [ "$kind" = include ]; then "$root/target/release/gyrodyn" emit "$dir/layout.yaml" > "$dir/src/gen.rs"; fi
    t=$(now); (cd "$dir" && CARGO_TARGET_DIR="$dir/target" cargo build -q); re=$(elapsed "$t")
    printf '| %s | %s | %.1f | %.2f |\n' "$spec" "$kind" "$clean" "$re"
  done
done
