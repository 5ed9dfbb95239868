#!/usr/bin/env bash
# `cmake --install` into a fresh prefix, then the installed tree used as a user would: the binary on
# PATH (from another directory), the Python package on PYTHONPATH, and a CMake project outside the
# source tree that finds it with find_package(lcagent). Each must find the installed assets.
#   tests/install/check_install.sh BUILD_DIR PYTHON PYTHON_SITE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
python=$2
site=$3
here=$(cd "$(dirname "$0")" && pwd)
prefix=$(mktemp -d "${TMPDIR:-/tmp}/lcagent-install.XXXXXX")
trap 'rm -rf "$prefix"' EXIT
unset LCAGENT_ASSETS LCAGENT_SENTENCEPIECE_SHIM
cmake --install "$build" --prefix "$prefix" > "$prefix.log" || { cat "$prefix.log"; exit 1; }
rm -f "$prefix.log"
cd "$prefix"

echo "== the binary on PATH"
PATH="$prefix/bin:$PATH" lcagent plan "Stack all three objects"
PATH="$prefix/bin:$PATH" lcagent episode --seed 1 --out "$prefix/episode" --quiet > /dev/null
test -f "$prefix/episode/episode.mp4"
# The report writer is installed beside the assets (share/lcagent/scripts) and films with this binary.
cp -r "$prefix/share/lcagent/assets/models/policy_stack" "$prefix/policy_run"
PATH="$prefix/bin:$PATH" lcagent report "$prefix/policy_run" --quiet
grep -q "^# Run: Stack the red object on the blue object" "$prefix/policy_run/report.md"
test -f "$prefix/policy_run/report_files/run_episodes/episode_00/episode.mp4"

echo "== the Python package"
PYTHONPATH="$prefix/$site" "$python" - "$prefix" <<'PY'
import sys
import lcagent
prefix = sys.argv[1]
assert lcagent.__file__.startswith(prefix), lcagent.__file__
assert lcagent.asset_dir().startswith(prefix), lcagent.asset_dir()
env = lcagent.StackEnv(cameras=False)
obs, info = env.reset(seed=0)
print("imported from", lcagent.__file__, "| assets", lcagent.asset_dir(), "|", info["task"])
PY

echo "== a CMake project using find_package(lcagent)"
cmake -S "$here/consumer" -B "$prefix/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$prefix/consumer.log" \
  || { cat "$prefix/consumer.log"; exit 1; }
cmake --build "$prefix/consumer" > "$prefix/consumer.log" || { cat "$prefix/consumer.log"; exit 1; }
out=$("$prefix/consumer/lcagent_consumer")
echo "$out"
grep -q "^assets $prefix/share/lcagent/assets" <<< "$out"
echo "install check passed"
