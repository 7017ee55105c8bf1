#!/usr/bin/env bash
# Coverage-guided fuzzing of the input parsers with cargo-fuzz (libFuzzer);
# docs/reliability.md, "Fuzzing", says what each target feeds and promises.
#
#   scripts/fuzz.sh [SECONDS] [TARGET ...]
#
# Runs every target of fuzz/ (or the ones named) for SECONDS each (default 30),
# starting from the tracked seeds (fuzz/seeds/<target>) and the inputs of past
# findings (fuzz/regressions/<target>), growing an untracked corpus in
# fuzz/corpus/<target>, and prints per target the executions per second and the
# corpus size libFuzzer reports. Exits non-zero if any target crashed, panicked,
# hung or went past the memory bounds; the input that did it is kept in
# fuzz/artifacts/<target>/ (reproduce: `scripts/fuzz.sh repro TARGET FILE`).
#
# Installs cargo-fuzz (pinned) if it is missing and libtorch (scripts/libtorch.sh)
# for the checkpoint target. The build goes to its own target directory,
# FUZZ_TARGET_DIR (default: fuzz-target in the cache scripts/libtorch.sh uses). The toolchain is stable rustc: RUSTC_BOOTSTRAP=1
# lets it take the -Z flags of AddressSanitizer, which also enforces
# -malloc_limit_mb (FUZZ_SANITIZER=none fuzzes without it, about twice as fast).
set -euo pipefail

CARGO_FUZZ_VERSION=0.13.2
# The memory bounds: a process over 2 GiB, or one allocation over 512 MiB, is a
# finding (an input must be refused before it allocates that much).
RSS_LIMIT_MB=2048
MALLOC_LIMIT_MB=512
# An input that takes longer than this is a finding (a hang).
TIMEOUT_S=10

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo"
say() { echo "fuzz: $*" >&2; }

export RUSTC_BOOTSTRAP=1
sanitizer=${FUZZ_SANITIZER:-address}
# The fuzz build's own target directory, cached outside the repo like libtorch:
# a fresh clone (CI's) then rebuilds only the workspace's crates, not the
# instrumented dependencies (libtorch's C++ wrapper among them).
cache="${RIS_UAV_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/ris-uav}"
target_dir=${FUZZ_TARGET_DIR:-$cache/fuzz-target}
build_flags=(--debug-assertions --sanitizer "$sanitizer" --target-dir "$target_dir")
limits=(-rss_limit_mb=$RSS_LIMIT_MB -malloc_limit_mb=$MALLOC_LIMIT_MB -timeout=$TIMEOUT_S)

# libtorch's resolved directory (not the clone's `.libtorch` link), so every
# clone builds torch-sys with the same LIBTORCH and shares the cached build.
LIBTORCH=$(./scripts/libtorch.sh --print)
export LIBTORCH
if ! cargo fuzz --version 2>/dev/null | grep -qx "cargo-fuzz $CARGO_FUZZ_VERSION"; then
  say "installing cargo-fuzz $CARGO_FUZZ_VERSION"
  cargo install cargo-fuzz --version "$CARGO_FUZZ_VERSION" --locked
fi

cd fuzz
if [ "${1:-}" = "repro" ]; then
  [ $# -eq 3 ] || { say "usage: scripts/fuzz.sh repro TARGET FILE"; exit 2; }
  exec cargo fuzz run "${build_flags[@]}" "$2" "$3" -- "${limits[@]}"
fi

seconds=${1:-30}
[[ "$seconds" =~ ^[0-9]+$ ]] && [ "$seconds" -ge 1 ] || { say "SECONDS must be a whole number >= 1, got '$seconds'"; exit 2; }
shift || true
if [ $# -gt 0 ]; then
  targets=("$@")
else
  mapfile -t targets < <(cargo fuzz list)
fi

say "building ${#targets[@]} target(s), sanitizer $sanitizer"
cargo fuzz build "${build_flags[@]}"

failed=()
for target in "${targets[@]}"; do
  [ -d "seeds/$target" ] || { say "unknown target '$target' (no fuzz/seeds/$target)"; exit 2; }
  mkdir -p "corpus/$target" "artifacts/$target" logs
  dirs=("corpus/$target" "seeds/$target")
  [ -d "regressions/$target" ] && dirs+=("regressions/$target")
  log="logs/$target.log"
  status=0
  cargo fuzz run "${build_flags[@]}" "$target" "${dirs[@]}" -- \
    "${limits[@]}" -max_total_time="$seconds" -print_final_stats=1 >"$log" 2>&1 || status=$?
  # libFuzzer's last status line: "#N DONE cov: .. corp: UNITS/BYTES .. exec/s: E ..".
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  corp=$(sed -n 's/.* corp: \([^ ]*\).*/\1/p' <<<"$last")
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -n 1)
  if [ "$status" -eq 0 ]; then
    printf 'fuzz: %-18s ok      %6s s  %9s execs  %7s exec/s  corpus %-12s peak rss %s MB\n' \
      "$target" "$seconds" "${execs:-?}" "${rate:-?}" "${corp:-?}" "${rss:-?}"
  elif [ "$status" -eq 72 ]; then
    # libFuzzer's exit code for SIGINT or SIGTERM from outside: no finding, but
    # the target did not run its time either.
    printf 'fuzz: %-18s INTERRUPTED (a signal from outside) after %s execs; see %s\n' \
      "$target" "${execs:-?}" "fuzz/$log"
    failed+=("$target")
  else
    printf 'fuzz: %-18s FAILED  (exit %s); the end of %s:\n' "$target" "$status" "fuzz/$log"
    grep -v -E '^(#[0-9]+|INFO:|MS:|base unit:|0x|\\x|Compiling|Finished|Running)' "$log" | tail -n 40 | sed 's/^/    /'
    failed+=("$target")
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  say "FAILED: ${failed[*]} (inputs in fuzz/artifacts/<target>/)"
  exit 1
fi
say "all ${#targets[@]} target(s) ran ${seconds} s without a finding"
