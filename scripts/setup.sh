# Shared setup for ./run.sh and ./test.sh: the Debian 12 packages the build uses (and no others).
# Sourced, not executed. Installs only what is missing (apt-get update + install), and is
# silent when everything is already there. All output goes to stderr so that stdout stays
# reserved for the command run.sh executes.

ASYMTRE_PACKAGES=(
  g++ clang cmake ninja-build git pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev libboost-math-dev
  libclang-rt-14-dev clang-format clang-tidy
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libeigen3-dev gnuplot-nox
  coinor-libcbc-dev
  # CBC's pkg-config flags carry -lz (coinutils.pc) but no package of CBC's depends on zlib's
  # development files: found by building in a bare Debian 12 root (scripts/fresh-check.sh).
  zlib1g-dev
  # The DDS runtime: Cyclone DDS's C library and CMake package, and idlc (idlc_generate needs it).
  cyclonedds-dev cyclonedds-tools
)

# Prints the packages of ASYMTRE_PACKAGES that are not installed, one per line.
asymtre_missing_packages() {
  local p status
  for p in "${ASYMTRE_PACKAGES[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    [[ "$status" == "install ok installed" ]] || echo "$p"
  done
}

# Installs the missing packages; returns non-zero when that is impossible or fails.
asymtre_setup() {
  if ! command -v dpkg-query >/dev/null 2>&1; then
    echo "setup: dpkg-query not found; this script expects Debian 12. Install the packages listed in scripts/setup.sh by hand." >&2
    return 1
  fi
  local missing
  mapfile -t missing < <(asymtre_missing_packages)
  ((${#missing[@]} == 0)) && return 0

  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      echo "setup: missing packages (${missing[*]}) and neither root nor sudo is available" >&2
      return 1
    fi
  fi
  echo "setup: installing ${missing[*]}" >&2
  {
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q &&
      "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
  } 1>&2 || {
    echo "setup: apt-get failed while installing: ${missing[*]}" >&2
    return 1
  }
  mapfile -t missing < <(asymtre_missing_packages)
  if ((${#missing[@]})); then
    echo "setup: still missing after install: ${missing[*]}" >&2
    return 1
  fi
}
