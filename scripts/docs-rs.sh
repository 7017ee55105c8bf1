#!/usr/bin/env bash
# Builds every published crate's documentation the way docs.rs does, without
# libtorch: DOCS_RS=1, the features and rustdoc arguments of the crate's
# [package.metadata.docs.rs], `--cfg docsrs`, `cargo doc --no-deps` one crate at
# a time, warnings as errors.
#
#   ./scripts/docs-rs.sh            # every crate with publish != false
#   ./scripts/docs-rs.sh ris-uav-ppo ris-uav   # only these
#
# docs.rs has no libtorch, so the tch-based crates (ris-uav-ppo, ris-uav-agents,
# ris-uav-experiments, the ris-uav facade with its default `ppo` feature) are
# documented with their `doc-only` feature: torch-sys's build script then links
# and compiles nothing (it does not look at DOCS_RS itself). To be sure no
# libtorch is used, the build runs in a temporary copy of the working tree
# without .cargo/ (whose [env] LIBTORCH points at .libtorch) and without the
# .libtorch link, with LIBTORCH set to an empty directory (a torch-sys that went
# looking would fail there), the other LIBTORCH_* variables unset and libtorch
# dropped from LD_LIBRARY_PATH.
#
# Its cargo target directory is its own (${CARGO_TARGET_DIR:-target}/docs-rs),
# so normal builds are not invalidated. docs.rs uses a nightly rustdoc; this
# uses the toolchain at hand.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
say() { echo "docs-rs: $*" >&2; }
die() { echo "docs-rs: error: $*" >&2; exit 1; }
command -v jq >/dev/null || die "jq is missing (apt-get install jq)"

target_dir=${CARGO_TARGET_DIR:-$repo/target}
case "$target_dir" in /*) ;; *) target_dir="$repo/$target_dir" ;; esac
target_dir="$target_dir/docs-rs"

work=$(mktemp -d "${TMPDIR:-/tmp}/ris-uav-docs-rs.XXXXXX")
trap 'rm -rf "$work"' EXIT
mkdir "$work/tree" "$work/no-libtorch"

# The working tree as git sees it (tracked and untracked, not ignored), minus
# the cargo config; symlinks (the crates' LICENSE files) are copied as links.
(cd "$repo" && git ls-files -z --cached --others --exclude-standard \
  | grep -zv '^\.cargo/' \
  | tar -c --null --no-recursion --ignore-failed-read -T - -f -) 2>/dev/null \
  | tar -x -C "$work/tree" -f -
[ -f "$work/tree/Cargo.toml" ] || die "copying the working tree failed"
[ ! -e "$work/tree/.libtorch" ] && [ ! -e "$work/tree/.cargo" ] || die "libtorch config leaked into the copy"

# No libtorch anywhere on the paths.
unset LIBTORCH_USE_PYTORCH LIBTORCH_INCLUDE LIBTORCH_LIB LIBTORCH_STATIC \
  LIBTORCH_CXX11_ABI LIBTORCH_BYPASS_VERSION_CHECK TORCH_CUDA_VERSION
export LIBTORCH="$work/no-libtorch"
if [ -n "${LD_LIBRARY_PATH:-}" ]; then
  LD_LIBRARY_PATH=$(tr ':' '\n' <<<"$LD_LIBRARY_PATH" | grep -v torch | paste -sd: -)
  export LD_LIBRARY_PATH
fi
export DOCS_RS=1 CARGO_TARGET_DIR="$target_dir"

cd "$work/tree"
# name, features, all-features, no-default-features, rustdoc-args per crate.
metadata=$(cargo metadata --no-deps --format-version 1 --locked)
mapfile -t crates < <(jq -r '.packages[] | select(.publish != []) | .name' <<<"$metadata" | sort)
[ $# -gt 0 ] && crates=("$@")
[ ${#crates[@]} -gt 0 ] || die "no published crates found"

start=$SECONDS
failed=()
for crate in "${crates[@]}"; do
  spec=$(jq -c --arg n "$crate" '.packages[] | select(.name == $n) | .metadata.docs.rs // {}' <<<"$metadata")
  [ -n "$spec" ] || die "no crate named $crate in the workspace"
  args=(doc --no-deps --locked -p "$crate")
  features=$(jq -r '(.features // []) | join(",")' <<<"$spec")
  [ -n "$features" ] && args+=(--features "$features")
  [ "$(jq -r '."all-features" // false' <<<"$spec")" = true ] && args+=(--all-features)
  [ "$(jq -r '."no-default-features" // false' <<<"$spec")" = true ] && args+=(--no-default-features)
  rustdoc_args=$(jq -r '(."rustdoc-args" // []) | join(" ")' <<<"$spec")
  say "$crate: cargo ${args[*]}"
  RUSTDOCFLAGS="-D warnings --cfg docsrs${rustdoc_args:+ $rustdoc_args}" cargo "${args[@]}" \
    || { say "$crate: FAILED"; failed+=("$crate"); }
done
[ ${#failed[@]} -eq 0 ] \
  || die "${#failed[@]} of ${#crates[@]} crates do not document as on docs.rs: ${failed[*]} ($((SECONDS - start)) s)"
say "ok: ${#crates[@]} crates (${crates[*]}) in $((SECONDS - start)) s, docs in $target_dir/doc"
