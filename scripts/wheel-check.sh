#!/usr/bin/env bash
# Checks the Python wheel as a user gets it: `maturin build --release` of
# crates/python, the wheel's contents (the typed package: py.typed, the stub of
# the native module, the licence) and metadata (licence, requires-python,
# classifiers, project URLs, readme), then an install into a fresh virtual
# environment (numpy and gymnasium from PyPI) and an import from a directory
# outside the repository.
#
#   ./scripts/wheel-check.sh          # PYTHON=python3.X to install with another interpreter
#
# maturin comes from scripts/python.sh's cached venv; the Rust build goes to
# ${CARGO_TARGET_DIR:-target}/python, shared with scripts/python.sh.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
say() { echo "wheel-check: $*" >&2; }
die() { echo "wheel-check: error: $*" >&2; exit 1; }
start=$SECONDS

venv_python=$("$repo/scripts/python.sh" setup) || die "scripts/python.sh setup failed"
target_dir=${CARGO_TARGET_DIR:-$repo/target}
case "$target_dir" in /*) ;; *) target_dir="$repo/$target_dir" ;; esac

work=$(mktemp -d "${TMPDIR:-/tmp}/ris-uav-wheel.XXXXXX")
trap 'rm -rf "$work"' EXIT

say "maturin build --release"
CARGO_TARGET_DIR="$target_dir/python" "$venv_python" -m maturin build --release --quiet \
  --manifest-path "$repo/crates/python/Cargo.toml" --interpreter "$venv_python" --out "$work/wheels" >&2 \
  || die "maturin build failed"
wheels=("$work"/wheels/*.whl)
[ ${#wheels[@]} -eq 1 ] && [ -f "${wheels[0]}" ] || die "expected one wheel, got: ${wheels[*]}"
wheel=${wheels[0]}
say "built $(basename "$wheel")"

# Contents and metadata, read from the wheel itself.
"$venv_python" - "$wheel" <<'EOF' || die "the wheel's contents or metadata are incomplete"
import email, sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
need = ["ris_uav/__init__.py", "ris_uav/py.typed", "ris_uav/_ris_uav.pyi"]
missing = [n for n in need if n not in names]
if not any(n.startswith("ris_uav/_ris_uav") and n.endswith(".so") for n in names):
    missing.append("ris_uav/_ris_uav*.so")
if not any(n.endswith(".dist-info/licenses/LICENSE") for n in names):
    missing.append("*.dist-info/licenses/LICENSE")
meta_name = next(n for n in names if n.endswith(".dist-info/METADATA"))
meta = email.message_from_bytes(zipfile.ZipFile(sys.argv[1]).read(meta_name))
for field in ["License-Expression", "Requires-Python", "Classifier", "Project-URL", "Description-Content-Type"]:
    if not meta.get_all(field):
        missing.append("METADATA " + field)
if meta.get("License-Expression") != "MIT":
    missing.append("License-Expression: MIT")
if missing:
    sys.exit("missing: " + ", ".join(missing))
print("wheel-check: contents ok (py.typed, stub, native module, LICENSE); metadata: "
      f"License-Expression {meta['License-Expression']}, Requires-Python {meta['Requires-Python']}, "
      f"{len(meta.get_all('Classifier'))} classifiers, {len(meta.get_all('Project-URL'))} project URLs",
      file=sys.stderr)
EOF

python=${PYTHON:-python3}
say "fresh venv ($("$python" --version 2>&1)), pip install the wheel"
"$python" -m venv "$work/venv" || die "python -m venv failed"
"$work/venv/bin/python" -m pip install --disable-pip-version-check -q "$wheel" >&2 \
  || die "pip install of the wheel failed"

mkdir "$work/elsewhere"
cd "$work/elsewhere"
"$work/venv/bin/python" - <<'EOF' || die "importing or using the installed package failed"
import os, sys
import gymnasium as gym
import ris_uav

location = os.path.dirname(ris_uav.__file__)
assert "site-packages" in location, location
assert os.path.exists(os.path.join(location, "py.typed"))
env = ris_uav.RisUavEnv()
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
assert env.observation_space.contains(obs)
env = gym.make("RisUav-v0", preset="paper")
env.reset(seed=1)
print(f"wheel-check: import ok from {os.getcwd()}: ris_uav {ris_uav.__version__} at {location}",
      file=sys.stderr)
EOF
say "ok in $((SECONDS - start)) s"
