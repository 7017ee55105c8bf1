#!/usr/bin/env bash
# The Python package (crates/python, `ris_uav` on PyPI as ris-uav): a cached
# virtual environment with its build and test tools, the package built into it,
# and its tests.
#
#   ./scripts/python.sh            # set up (once) and build; prints the venv's python
#   ./scripts/python.sh test       # ... then run pytest on crates/python/tests
#   ./scripts/python.sh python ARGS  # ... then run the venv's python with ARGS
#   ./scripts/python.sh setup      # only the virtual environment
#
# Idempotent and cached like scripts/libtorch.sh: the first run creates
#   ${RIS_UAV_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/ris-uav}/python-<hash>
# (<hash> of crates/python/requirements-dev.txt and the interpreter) with the
# pinned maturin, numpy, gymnasium, pytest and stable-baselines3 from PyPI; later
# runs reuse it without downloading anything. stable-baselines3 needs torch: the
# venv sees the torch 2.13.0 of scripts/libtorch.sh's cached venv (run first, so
# no second copy of torch is downloaded) through a .pth file.
#
# The build is `maturin build --release` into target/python (its own cargo target
# directory: the extension module's features differ from a plain `cargo build`'s,
# so sharing target/ would rebuild pyo3 each time), then the wheel is installed
# into the venv. Cargo rebuilds nothing when nothing changed.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
say() { echo "python: $*" >&2; }
die() { echo "python: error: $*" >&2; exit 1; }

cmd=${1:-build}
[ $# -gt 0 ] && shift
case "$cmd" in
  setup|build|test|python) ;;
  *) die "unknown command '$cmd' (expected setup, build, test or python)" ;;
esac

requirements="$repo/crates/python/requirements-dev.txt"

# torch for stable-baselines3: the Python package of scripts/libtorch.sh's venv.
torch_dir=$("$repo/scripts/libtorch.sh" --print) || die "scripts/libtorch.sh failed"
torch_site=$(dirname "$torch_dir")
base_python=python3
if [ -x "$torch_site/../../../bin/python" ]; then
  # The same interpreter as torch's venv, so torch's compiled modules load.
  base_python=$(cd "$torch_site/../../../bin" && pwd)/python
fi
command -v "$base_python" >/dev/null || die "python3 is missing; install it (apt-get install python3 python3-venv)"
py_version=$("$base_python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')

hash=$( { cat "$requirements"; echo "$py_version"; echo "$torch_site"; } | sha256sum | cut -c1-12)
cache="${RIS_UAV_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/ris-uav}/python-$hash"
venv="$cache/venv"
stamp="$cache/.installed"

if ! { [ -f "$stamp" ] && [ -x "$venv/bin/python" ] && "$venv/bin/python" -c "import maturin, gymnasium, numpy, pytest, stable_baselines3, pettingzoo, supersuit, torch" >/dev/null 2>&1; }; then
  [ -f "$stamp" ] && say "cached venv at $venv is broken; reinstalling"
  rm -f "$stamp"
  mkdir -p "$cache"
  if [ ! -x "$venv/bin/python" ]; then
    say "creating virtual environment in $venv (Python $py_version)"
    "$base_python" -m venv "$venv" >&2 || die "python -m venv failed; install python3-venv and rerun"
  fi
  site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  if [ -d "$torch_site/torch" ]; then
    echo "$torch_site" > "$site/ris_uav_torch.pth"
  fi
  if ! "$venv/bin/python" -c "import torch" >/dev/null 2>&1; then
    rm -f "$site/ris_uav_torch.pth"
    say "torch of scripts/libtorch.sh is not importable from Python $py_version; installing torch==2.13.0 into the venv"
  fi
  say "installing $(grep -cv '^#' "$requirements") pinned packages into $venv (once)"
  "$venv/bin/python" -m pip install --disable-pip-version-check -q -r "$requirements" >&2 \
    || die "pip install -r $requirements failed (see above); rerun scripts/python.sh"
  "$venv/bin/python" -c "import maturin, gymnasium, numpy, pytest, stable_baselines3, pettingzoo, supersuit, torch" \
    || die "the venv's packages cannot be imported"
  touch "$stamp"
fi
say "venv ready: $venv"
[ "$cmd" = setup ] && { echo "$venv/bin/python"; exit 0; }

wheels="$repo/target/python/wheels"
rm -rf "$wheels"
say "building the ris-uav wheel (cargo target dir target/python)"
CARGO_TARGET_DIR="$repo/target/python" VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" \
  "$venv/bin/maturin" build --release --quiet --manifest-path "$repo/crates/python/Cargo.toml" \
  --interpreter "$venv/bin/python" --compatibility linux --out "$wheels" >&2 \
  || die "maturin build failed (see above)"
"$venv/bin/python" -m pip install --disable-pip-version-check -q --no-deps --force-reinstall "$wheels"/*.whl >&2 \
  || die "installing the wheel failed"
say "installed $(basename "$wheels"/*.whl)"

case "$cmd" in
  build) echo "$venv/bin/python" ;;
  test) cd "$repo/crates/python" && exec "$venv/bin/python" -m pytest -q "$@" ;;
  python) exec "$venv/bin/python" "$@" ;;
esac
