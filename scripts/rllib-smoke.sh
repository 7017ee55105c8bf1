#!/usr/bin/env bash
# RLlib trains on the fleet: crates/python/tests/rllib_smoke.py (two PPO
# iterations of one policy shared by 3 UAVs through RLlib's PettingZoo
# wrapper, on the local machine) in a cached venv of its own,
#   ${RIS_UAV_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/ris-uav}/rllib-<hash>
# with crates/python/requirements-rllib.txt (ray[rllib] pins gymnasium 1.2.2,
# the test venv 1.4.0), torch from scripts/libtorch.sh's venv through a .pth
# file, and the wheel scripts/python.sh builds.
#
#   ./scripts/rllib-smoke.sh
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
say() { echo "rllib-smoke: $*" >&2; }
die() { echo "rllib-smoke: error: $*" >&2; exit 1; }

requirements="$repo/crates/python/requirements-rllib.txt"
torch_dir=$("$repo/scripts/libtorch.sh" --print) || die "scripts/libtorch.sh failed"
torch_site=$(dirname "$torch_dir")
base_python=python3
if [ -x "$torch_site/../../../bin/python" ]; then
  base_python=$(cd "$torch_site/../../../bin" && pwd)/python
fi
py_version=$("$base_python" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
hash=$( { cat "$requirements"; echo "$py_version"; echo "$torch_site"; } | sha256sum | cut -c1-12)
cache="${RIS_UAV_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/ris-uav}/rllib-$hash"
venv="$cache/venv"
stamp="$cache/.installed"
check="import ray.rllib, gymnasium, pettingzoo, supersuit, torch"

if ! { [ -f "$stamp" ] && "$venv/bin/python" -c "$check" >/dev/null 2>&1; }; then
  rm -f "$stamp"
  mkdir -p "$cache"
  [ -x "$venv/bin/python" ] || "$base_python" -m venv "$venv" >&2 || die "python -m venv failed"
  site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  [ -d "$torch_site/torch" ] && echo "$torch_site" > "$site/ris_uav_torch.pth"
  say "installing $(grep -cv '^#' "$requirements") pinned packages into $venv (once)"
  "$venv/bin/python" -m pip install --disable-pip-version-check -q -r "$requirements" >&2 \
    || die "pip install -r $requirements failed (see above)"
  "$venv/bin/python" -c "$check" || die "the venv's packages cannot be imported"
  touch "$stamp"
fi

"$repo/scripts/python.sh" build >/dev/null || die "scripts/python.sh build failed"
"$venv/bin/python" -m pip install --disable-pip-version-check -q --no-deps --force-reinstall \
  "$repo"/target/python/wheels/*.whl >&2 || die "installing the wheel failed"
# From a directory outside the repository, so the installed package is used.
work=$(mktemp -d "${TMPDIR:-/tmp}/ris-uav-rllib.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
"$venv/bin/python" "$repo/crates/python/tests/rllib_smoke.py"
