#!/usr/bin/env bash
# The style check of ./test.sh (scripts/README.md "Style"):
#   scripts/check-style.sh format           clang-format over every tracked C++ file
#   scripts/check-style.sh tidy BUILD_DIR   clang-tidy over the sources changed since the base
#   scripts/check-style.sh tidy BUILD_DIR --all   ... over every source in BUILD_DIR's compile_commands.json
#   scripts/check-style.sh --fix            reformat every tracked C++ file in place
# Exit 0 when clean, 1 with the offending files (and the diff or the diagnostics) on stderr,
# 2 on a usage error.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

usage() {
  sed -n '2,8p' "${BASH_SOURCE[0]}" >&2
  exit 2
}

tool() {  # the versioned binary Debian 12 installs, else the unversioned one
  local name=$1
  if command -v "$name-14" >/dev/null 2>&1; then echo "$name-14"
  elif command -v "$name" >/dev/null 2>&1; then echo "$name"
  else
    echo "check-style: $name not found (Debian 12 package: $name)" >&2
    exit 1
  fi
}

cxx_files() { git ls-files -- '*.cpp' '*.hpp' '*.cpp.in'; }

format_check() {
  local fmt bad=0 f
  fmt=$(tool clang-format)
  while IFS= read -r f; do
    if ! "$fmt" --style=file --assume-filename="${f%.in}" "$f" | cmp -s - "$f"; then
      echo "check-style: $f is not formatted (scripts/check-style.sh --fix); the difference:" >&2
      "$fmt" --style=file --assume-filename="${f%.in}" "$f" | diff -u "$f" - | head -n 40 >&2 || true
      bad=1
    fi
  done < <(cxx_files)
  ((bad == 0)) && echo "check-style: clang-format: $(cxx_files | wc -l) files formatted" >&2
  return $bad
}

format_fix() {
  local fmt f
  fmt=$(tool clang-format)
  while IFS= read -r f; do
    "$fmt" --style=file --assume-filename="${f%.in}" "$f" > "$f.fmt" && mv "$f.fmt" "$f"
  done < <(cxx_files)
}

# The .cpp files whose clang-tidy run covers a changed file: the file itself, or for a header
# its source and its test beside it.
tidy_targets() {
  local f base dir
  while IFS= read -r f; do
    case "$f" in
      *.cpp) echo "$f" ;;
      *.hpp)
        base=$(basename "$f" .hpp)
        dir=$(dirname "$f")
        [[ -f "$dir/$base.cpp" ]] && echo "$dir/$base.cpp"
        [[ -f "tests/$dir/${base}_test.cpp" ]] && echo "tests/$dir/${base}_test.cpp"
        ;;
    esac
  done | sort -u
}

tidy_check() {
  local build=$1 all=$2 tidy base files=() in_db=() f
  [[ -f "$build/compile_commands.json" ]] || {
    echo "check-style: $build/compile_commands.json not found: configure that build first" >&2
    exit 2
  }
  tidy=$(tool clang-tidy)
  if [[ "$all" == 1 ]]; then
    mapfile -t files < <(git ls-files -- '*.cpp')
    echo "check-style: clang-tidy over every source" >&2
  else
    base=${ASYMTRE_STYLE_BASE:-}
    if [[ -z "$base" ]]; then
      if git rev-parse -q --verify origin/main >/dev/null && [[ $(git rev-parse origin/main) != $(git rev-parse HEAD) ]]; then
        base=$(git merge-base origin/main HEAD)
      elif git rev-parse -q --verify HEAD~1 >/dev/null; then
        base=HEAD~1
      else
        echo "check-style: no base commit (a clone with one commit): clang-tidy over every source" >&2
        tidy_check "$build" 1
        return
      fi
    fi
    mapfile -t files < <({ git diff --name-only --diff-filter=d "$base" -- '*.cpp' '*.hpp'; git ls-files --others --exclude-standard -- '*.cpp' '*.hpp'; } | tidy_targets)
    echo "check-style: clang-tidy over the ${#files[@]} sources changed since $(git rev-parse --short "$base")" >&2
  fi
  for f in "${files[@]}"; do
    if grep -q "\"file\": \"$(pwd)/$f\"" "$build/compile_commands.json"; then in_db+=("$f")
    else echo "check-style: $f is not built by $build (skipped)" >&2
    fi
  done
  ((${#in_db[@]} == 0)) && return 0
  # A change of many files (a reformat, a rename) would take CI past its budget: the first ones
  # in path order are checked, and the message says how to check the rest.
  local max=${ASYMTRE_TIDY_MAX_FILES:-40}
  if [[ "$all" != 1 ]] && ((${#in_db[@]} > max)); then
    echo "check-style: ${#in_db[@]} changed sources; clang-tidy checks the first $max in path order (ASYMTRE_TIDY_MAX_FILES); all: scripts/check-style.sh tidy $build --all" >&2
    in_db=("${in_db[@]:0:max}")
  fi
  local jobs log
  jobs=$(nproc 2>/dev/null || echo 2)
  log=$(mktemp)
  # One clang-tidy per file, $jobs at a time; any diagnostic fails the check.
  if ! printf '%s\n' "${in_db[@]}" | xargs -P "$jobs" -n 1 "$tidy" -p "$build" --quiet >"$log" 2>&1; then
    grep -E "(error|warning):" "$log" | sort -u >&2 || cat "$log" >&2
    rm -f "$log"
    echo "check-style: clang-tidy found the problems above (.clang-tidy)" >&2
    return 1
  fi
  rm -f "$log"
  echo "check-style: clang-tidy: ${#in_db[@]} sources clean" >&2
}

case "${1:-}" in
  format) format_check ;;
  --fix) format_fix ;;
  tidy)
    [[ $# -ge 2 ]] || usage
    all=0
    [[ "${3:-}" == "--all" ]] && all=1
    [[ $# -le 3 && ( $# -eq 2 || "$all" == 1 ) ]] || usage
    tidy_check "$2" "$all"
    ;;
  *) usage ;;
esac
