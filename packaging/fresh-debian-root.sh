#!/usr/bin/env bash
# Runs a command in a brand-new Debian 12 root (debootstrap minbase) holding a
# clean clone of this repository's current commit: what a new user's machine
# has, so that a missing install step fails here and not for them.
#   packaging/fresh-debian-root.sh [--keep] [--cache DIR] -- COMMAND...
# COMMAND runs as root in the clone's top folder with QT_QPA_PLATFORM=offscreen.
# Needs root and Debian's package archive. The minbase root is made once and
# kept as a tarball in --cache (default /var/tmp/ringalign-fresh-root); every
# run unpacks the untouched tarball. Exit status: the command's (2: bad usage
# or the root could not be made).
set -euo pipefail
keep=0
cache=/var/tmp/ringalign-fresh-root
usage() { echo "usage: $0 [--keep] [--cache DIR] -- COMMAND..." >&2; exit 2; }
while (($#)); do
  case $1 in
    --keep) keep=1; shift ;;
    --cache) (($# >= 2)) || usage; cache=$2; shift 2 ;;
    --) shift; break ;;
    *) usage ;;
  esac
done
(($#)) || usage
[[ $(id -u) -eq 0 ]] || { echo "$0: needs root (chroot, mounts)" >&2; exit 2; }
repo=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
commit=$(git -C "$repo" rev-parse HEAD)

if ! command -v debootstrap >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null
fi
mkdir -p "$cache"
tarball=$cache/bookworm-minbase.tar
if [[ ! -s $tarball ]]; then
  echo "fresh-debian-root: making the minbase root (once; cached in $cache)" >&2
  staging=$(mktemp -d "$cache/staging.XXXX")
  if ! debootstrap --variant=minbase bookworm "$staging/root" >"$cache/debootstrap.log" 2>&1; then
    echo "fresh-debian-root: debootstrap failed; see $cache/debootstrap.log" >&2
    rm -rf --one-file-system "$staging"
    exit 2
  fi
  tar -C "$staging/root" -cf "$tarball.partial" . && mv "$tarball.partial" "$tarball"
  rm -rf --one-file-system "$staging"
fi

root=$(mktemp -d /var/tmp/ringalign-root.XXXX)
mounted=()
teardown() {
  # processes left inside (a window still up, say) would keep the mounts busy
  for proc in /proc/[0-9]*; do
    [[ $(readlink "$proc/root" 2>/dev/null) == "$root" ]] && kill -9 "${proc#/proc/}" 2>/dev/null
  done
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[i]}" 2>/dev/null || true; done
  if ((keep)); then echo "fresh-debian-root: left $root" >&2; else rm -rf --one-file-system "$root"; fi
}
trap teardown EXIT
trap 'exit 130' INT TERM
tar -C "$root" -xf "$tarball"
mount -t proc proc "$root/proc" && mounted+=("$root/proc")
mount -t sysfs sysfs "$root/sys" && mounted+=("$root/sys")
mount --bind /dev "$root/dev" && mounted+=("$root/dev")
mount --bind /dev/pts "$root/dev/pts" && mounted+=("$root/dev/pts")  # the emulator's ptys
cp -L /etc/resolv.conf "$root/etc/resolv.conf"
git clone -q --no-local "$repo" "$root/src"
git -C "$root/src" checkout -q "$commit"
echo "fresh-debian-root: $(git -C "$root/src" log -1 --format='%h %s') in a new Debian 12 root" >&2

command=$(printf '%q ' "$@")
set +e
chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb CI="${CI:-}" \
  PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  QT_QPA_PLATFORM=offscreen DEBIAN_FRONTEND=noninteractive \
  /bin/bash -c "cd /src && $command"
status=$?
set -e
exit $status
