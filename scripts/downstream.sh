#!/usr/bin/env bash
# Builds and runs the crates under tests/downstream as a user's own crates
# outside the workspace would be built (their own Cargo.toml and lock file,
# path dependencies on the published crates):
#
# - world: examples/extend.rs with the Cargo.toml lines of docs/extending.md
#   (a channel model, an objective, a phase solver and a policy of its own,
#   alone and in a fleet);
# - learner: PPO on an environment of its own, with ris-uav-rl and
#   ris-uav-ppo as its only ris-uav dependencies (checked here with
#   `cargo tree`).
#
# They build into the workspace's target directory (the same profiles, so
# the dependencies the workspace built are reused). Needs libtorch for the
# learner (scripts/libtorch.sh).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$repo/target}
say() { echo "downstream: $*" >&2; }

for crate in world learner; do
  dir="$repo/tests/downstream/$crate"
  say "$crate: build and run"
  (cd "$dir" && cargo run --quiet)
done

say "learner: its ris-uav dependencies"
deps=$(cd "$repo/tests/downstream/learner" && cargo tree -q -e normal --prefix none \
  | awk '{print $1}' | grep -E '^ris-uav' | sort -u | tr '\n' ' ')
[ "$deps" = "ris-uav-ppo ris-uav-rl " ] || {
  echo "downstream: the learner depends on more of ris-uav than the protocol and PPO: $deps" >&2
  exit 1
}
say "ok ($deps)"
