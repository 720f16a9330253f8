#!/usr/bin/env bash
# Proves the README's two commands on a bare Debian 12 root, not on this machine: makes a
# debootstrap minbase root of bookworm (cached as a tarball between runs), clones the current
# commit into a fresh copy of it, and runs ./run.sh there, then ./test.sh in another fresh copy.
# Prints each command's exit code and wall time; exits 0 only when both exit 0.
#
#   scripts/fresh-check.sh [--only run|test] [--commit REV] [--keep] [--refresh-cache]
#
# Needs root (debootstrap, chroot, mount); uses sudo when not root. Only committed work is
# checked: uncommitted changes are reported and left out. Logs: $ASYMTRE_FRESH_WORK (default
# /var/tmp/asymtre-fresh)/<command>.log. Run it before a change to dependencies, CMake files or
# scripts/setup.sh lands, and before an issue that touched them is closed.
set -euo pipefail

usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; }

only=""
commit=HEAD
keep=0
refresh=0
while (($#)); do
  case "$1" in
    --only)
      [[ $# -ge 2 && ( "$2" == run || "$2" == test ) ]] ||
        { echo "fresh-check: --only takes 'run' or 'test'" >&2; exit 2; }
      only=$2; shift 2 ;;
    --commit)
      [[ $# -ge 2 ]] || { echo "fresh-check: --commit needs a revision" >&2; exit 2; }
      commit=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --refresh-cache) refresh=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "fresh-check: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null 2>&1 ||
    { echo "fresh-check: needs root (debootstrap, chroot, mount) and sudo is not installed" >&2; exit 2; }
  exec sudo --preserve-env=ASYMTRE_FRESH_CACHE,ASYMTRE_FRESH_WORK,ASYMTRE_FRESH_MIRROR "$0" \
    ${only:+--only "$only"} --commit "$commit" $( ((keep)) && echo --keep) \
    $( ((refresh)) && echo --refresh-cache)
fi

rev=$(git -C "$repo" rev-parse --verify "$commit^{commit}" 2>/dev/null) ||
  { echo "fresh-check: '$commit' is not a commit of $repo" >&2; exit 2; }
if [[ -n "$(git -C "$repo" status --porcelain --untracked-files=no)" ]]; then
  echo "fresh-check: note: uncommitted changes in $repo are not part of the check" >&2
fi

cache_dir=${ASYMTRE_FRESH_CACHE:-/var/cache/asymtre-fresh}
work=${ASYMTRE_FRESH_WORK:-/var/tmp/asymtre-fresh}
mirror=${ASYMTRE_FRESH_MIRROR:-http://deb.debian.org/debian}
tarball="$cache_dir/bookworm-minbase.tar"
mkdir -p "$cache_dir" "$work"

# One fresh-check at a time per work folder: the roots and logs live there.
exec 9>"$work/.lock"
flock -n 9 || { echo "fresh-check: another fresh-check holds $work/.lock" >&2; exit 2; }

if ! command -v debootstrap >/dev/null 2>&1; then
  echo "fresh-check: installing debootstrap" >&2
  { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q debootstrap; } >&2 ||
    { echo "fresh-check: could not install debootstrap" >&2; exit 2; }
fi

if ((refresh)) || [[ ! -s "$tarball" ]]; then
  staging="$work/debootstrap"
  rm -rf --one-file-system "$staging"
  echo "fresh-check: debootstrap --variant=minbase bookworm ($mirror); log $work/debootstrap.log" >&2
  start=$SECONDS
  if ! debootstrap --variant=minbase bookworm "$staging" "$mirror" >"$work/debootstrap.log" 2>&1; then
    echo "fresh-check: debootstrap failed; last lines of $work/debootstrap.log:" >&2
    tail -n 20 "$work/debootstrap.log" >&2
    exit 2
  fi
  # Debian's package lists are fetched inside the root by setup.sh's apt-get update, as on a
  # new machine; the cached root carries none.
  rm -rf "$staging"/var/lib/apt/lists/* "$staging"/var/cache/apt/archives/*.deb
  tar -C "$staging" -cf "$tarball.tmp" . && mv -f "$tarball.tmp" "$tarball"
  rm -rf --one-file-system "$staging"
  echo "fresh-check: cached $tarball ($((SECONDS - start)) s)" >&2
fi

# Every mount a root gets is listed here, so the cleanup can take each one down and refuse to
# delete a root that still has one.
roots=()
unmount_root() {
  local root=$1 m
  for m in dev/pts dev/shm dev proc sys; do
    if mountpoint -q "$root/$m" 2>/dev/null; then
      umount "$root/$m" 2>/dev/null || umount -l "$root/$m" 2>/dev/null || true
    fi
  done
  if findmnt -rn -o TARGET | grep -q "^$root\(/\|$\)"; then
    echo "fresh-check: $root still has mounts; left in place" >&2
    return 1
  fi
}
cleanup() {
  local r
  for r in "${roots[@]}"; do
    unmount_root "$r" || continue
    ((keep)) || rm -rf --one-file-system "$r"
  done
}
trap cleanup EXIT

new_root() {
  local root=$1
  rm -rf --one-file-system "$root"
  mkdir -p "$root"
  roots+=("$root")
  tar -C "$root" -xf "$tarball"
  cp -L /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
  # A /dev of its own (not the host's bound in), so nothing the check does reaches host devices.
  mount -t tmpfs -o mode=755,nosuid dev "$root/dev"
  mknod -m 666 "$root/dev/null" c 1 3
  mknod -m 666 "$root/dev/zero" c 1 5
  mknod -m 666 "$root/dev/full" c 1 7
  mknod -m 666 "$root/dev/random" c 1 8
  mknod -m 666 "$root/dev/urandom" c 1 9
  mknod -m 666 "$root/dev/tty" c 5 0
  ln -s /proc/self/fd "$root/dev/fd"
  ln -s /proc/self/fd/0 "$root/dev/stdin"
  ln -s /proc/self/fd/1 "$root/dev/stdout"
  ln -s /proc/self/fd/2 "$root/dev/stderr"
  mkdir -p "$root/dev/pts" "$root/dev/shm"
  mount -t devpts -o newinstance,ptmxmode=0666 devpts "$root/dev/pts"
  ln -s pts/ptmx "$root/dev/ptmx"
  mount -t tmpfs -o mode=1777,nosuid,nodev shm "$root/dev/shm"
  mount -t proc proc "$root/proc"
  mount -t sysfs -o ro sysfs "$root/sys"
  # The bare root has no git: the clone is made from outside, at the commit under test.
  git clone --quiet --no-hardlinks "$repo" "$root/root/asymtre"
  git -C "$root/root/asymtre" checkout --quiet --detach "$rev"
}

run_in_root() {  # name command
  local name=$1 cmd=$2 root="$work/root-$1" log="$work/$1.log" start rc
  new_root "$root"
  echo "fresh-check: $cmd in a new bookworm minbase root ($root), commit ${rev:0:12}; log $log" >&2
  start=$SECONDS
  set +e
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    /bin/bash -c "cd /root/asymtre && $cmd" </dev/null >"$log" 2>&1
  rc=$?
  set -e
  results+=("$cmd: exit $rc in $((SECONDS - start)) s")
  echo "fresh-check: ${results[-1]}" >&2
  if ((rc != 0)); then
    echo "fresh-check: last lines of $log:" >&2
    tail -n 30 "$log" >&2
    failed=1
  fi
  unmount_root "$root" || true
}

results=()
failed=0
[[ "$only" == test ]] || run_in_root run ./run.sh
[[ "$only" == run ]] || run_in_root test ./test.sh
echo "fresh-check: commit $rev" 
for r in "${results[@]}"; do echo "fresh-check: $r"; done
exit $failed
