#!/usr/bin/env bash
# Runs the `asymtre` CLI (release build): ./run.sh ARGS == asymtre ARGS; with no ARGS the
# main job, `asymtre table5` (Table V measured; JSON report in results/table5.json). Setup and build output never reach stdout (it carries only the
# command's output, so it can be piped into jq); the build log is printed only on failure.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
caller="$PWD"  # relative paths in ARGS are the caller's
cd "$root"
source scripts/setup.sh
asymtre_setup

build=build/release
log="$build/run-build.log"
mkdir -p "$build"
# Configure once; afterwards ninja re-runs cmake itself when a CMakeLists changes.
if [[ ! -f "$build/build.ninja" ]]; then
  if ! cmake --preset release >"$log" 2>&1; then
    echo "run.sh: configure failed:" >&2
    cat "$log" >&2
    exit 2
  fi
fi
if ! cmake --build --preset release --target asymtre -j "$(nproc 2>/dev/null || echo 2)" >"$log" 2>&1; then
  echo "run.sh: build failed:" >&2
  cat "$log" >&2
  exit 2
fi

(($# == 0)) && set -- table5
cd "$caller"
exec "$root/$build/experiments/asymtre" "$@"
