#!/usr/bin/env bash
# Full check on a fresh Debian 12 machine: install what is missing, check the layout
# (clang-format), build the `ci` preset (warnings as errors, ASan + UBSan), check the changed
# sources with clang-tidy, run every test, run the threaded tests under ThreadSanitizer, then
# build and briefly run the fuzzers (scripts/README.md).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
source scripts/setup.sh
asymtre_setup

jobs=$(nproc 2>/dev/null || echo 2)
start=$SECONDS

echo "test.sh: style (clang-format)" >&2
scripts/check-style.sh format
echo "test.sh: configure (ci)" >&2
cmake --preset ci >&2
echo "test.sh: build (ci, -j$jobs)" >&2
cmake --build --preset ci -j "$jobs" >&2
echo "test.sh: style (clang-tidy on the changed sources)" >&2
scripts/check-style.sh tidy build/ci
echo "test.sh: ctest (ci)" >&2
ctest --preset ci --output-on-failure --parallel 2

# ThreadSanitizer: the tests of the code that shares state between threads (the test preset's
# filter names them); a data race fails the test.
echo "test.sh: configure + build (tsan)" >&2
cmake --preset tsan >&2
cmake --build --preset tsan -j "$jobs" >&2
echo "test.sh: ctest (tsan)" >&2
ctest --preset tsan --output-on-failure --parallel 2

# Fuzzers: only with clang; a crash (non-zero exit) fails the script.
fuzz_seconds=${ASYMTRE_FUZZ_SECONDS:-20}
if command -v clang++ >/dev/null 2>&1; then
  # Without clang's sanitizer runtime the fuzz preset fails in CMake's compiler check with a
  # linker error that names no package: check it first.
  if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' |
      clang++ -x c++ -fsanitize=fuzzer,address,undefined -o /dev/null - >/dev/null 2>&1; then
    echo "test.sh: clang++ cannot link -fsanitize=fuzzer,address,undefined: install the Debian 12 package 'libclang-rt-14-dev'" >&2
    exit 1
  fi
  echo "test.sh: configure + build (fuzz)" >&2
  cmake --preset fuzz >&2
  # Only the fuzz targets (and what they link): the rest is built and tested above.
  if [[ -d build/fuzz/tests/fuzz ]]; then
    cmake --build --preset fuzz -j "$jobs" --target tests/fuzz/all >&2
  fi
  shopt -s nullglob
  fuzzers=()
  for f in build/fuzz/tests/fuzz/*; do
    [[ -f "$f" && -x "$f" ]] && fuzzers+=("$f")
  done
  if ((${#fuzzers[@]} == 0)); then
    echo "test.sh: no fuzz targets yet" >&2
  fi
  for f in "${fuzzers[@]}"; do
    name=$(basename "$f")
    corpus=()
    # A per-target corpus folder wins over the shared one; the seeds are copied so that
    # what libFuzzer adds does not land in the source tree.
    short=${name#asymtre_}
    short=${short%_fuzz}
    for c in "tests/fuzz/corpus/$name" "tests/fuzz/corpus/$short" tests/fuzz/corpus; do
      if [[ -d "$c" ]]; then
        work="build/fuzz/corpus-$name"
        mkdir -p "$work"
        find "$c" -maxdepth 1 -type f -exec cp -f {} "$work"/ \;
        corpus=("$work")
        break
      fi
    done
    echo "test.sh: fuzz $name for ${fuzz_seconds}s" >&2
    if ! "$f" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="build/fuzz/" "${corpus[@]}" >"build/fuzz/$name.log" 2>&1; then
      echo "test.sh: fuzzer $name failed; last lines of build/fuzz/$name.log:" >&2
      tail -n 40 "build/fuzz/$name.log" >&2
      exit 1
    fi
  done
else
  echo "test.sh: clang++ not found, fuzzers skipped" >&2
fi

echo "test.sh: all passed in $((SECONDS - start))s" >&2
