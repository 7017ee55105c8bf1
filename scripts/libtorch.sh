#!/usr/bin/env bash
# Provision libtorch for the tch-based crates (ris-uav-ppo and what depends on it).
#
# Idempotent and cached: the first run installs torch==2.13.0 (the version tch 0.26
# is built against) from PyPI into a virtual environment under
#   ${RIS_UAV_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/ris-uav}/torch-2.13.0
# and later runs reuse it without downloading anything.
#
# A user who already has libtorch sets LIBTORCH=/path/to/libtorch and this script
# only checks it.
#
# Links <repo>/.libtorch to it: .cargo/config.toml points torch-sys and the loader
# path of `cargo run` / `cargo test` there.
#
# Messages go to stderr; with --print the libtorch directory (the one holding
# lib/ and include/) is also printed on stdout, for scripts.
set -euo pipefail

TORCH_VERSION=2.13.0
print=false
[ "${1:-}" = "--print" ] && print=true
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
say() { echo "libtorch: $*" >&2; }
done_at() {
  ln -sfn "$1" "$repo/.libtorch"
  say "ready: $1 (linked at .libtorch)"
  if $print; then echo "$1"; fi
  exit 0
}
die() { echo "libtorch: error: $*" >&2; exit 1; }

check_dir() {
  [ -d "$1/lib" ] && [ -d "$1/include" ] && ls "$1"/lib/libtorch_cpu.* >/dev/null 2>&1
}

if [ -n "${LIBTORCH:-}" ]; then
  check_dir "$LIBTORCH" || die "LIBTORCH=$LIBTORCH has no lib/libtorch_cpu.* and include/; point it at a libtorch $TORCH_VERSION directory, or unset it to let this script install one"
  done_at "$LIBTORCH"
fi

cache="${RIS_UAV_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/ris-uav}/torch-$TORCH_VERSION"
venv="$cache/venv"
stamp="$cache/.installed"

find_torch() {
  "$venv/bin/python" -W ignore - <<'PY'
import os, torch
print(os.path.dirname(torch.__file__))
PY
}

if [ -f "$stamp" ] && [ -x "$venv/bin/python" ]; then
  if dir=$(find_torch 2>/dev/null) && check_dir "$dir"; then
    done_at "$dir"
  fi
  say "cached install at $venv is broken; reinstalling"
  rm -f "$stamp"
fi

command -v python3 >/dev/null || die "python3 is missing; install it (apt-get install python3 python3-venv) and rerun scripts/libtorch.sh"
mkdir -p "$cache"
if [ ! -x "$venv/bin/python" ]; then
  say "creating virtual environment in $venv"
  python3 -m venv "$venv" >&2 || die "python3 -m venv failed; install python3-venv (apt-get install python3-venv) and rerun scripts/libtorch.sh"
fi
say "installing torch==$TORCH_VERSION into $venv (about 4.7 GB, a few minutes, once)"
"$venv/bin/python" -m pip install --disable-pip-version-check -q "torch==$TORCH_VERSION" >&2 \
  || die "pip install torch==$TORCH_VERSION failed (see above); rerun scripts/libtorch.sh, or set LIBTORCH to an existing libtorch $TORCH_VERSION"
dir=$(find_torch) || die "torch installed but cannot be imported from $venv"
check_dir "$dir" || die "torch at $dir has no lib/libtorch_cpu.*"
touch "$stamp"
done_at "$dir"
