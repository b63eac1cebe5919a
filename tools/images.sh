#!/usr/bin/env bash
# Builds the dockline runtime image from this checkout's build/ with podman (docker where
# podman is missing), without any registry: the base image (Debian 12 minbase and
# docker/runtime-packages.txt) is made from Debian's archive with debootstrap and imported,
# once; then docker/Dockerfile adds the binaries, plugins, bringup/ and config/.
#   tools/images.sh [--rebuild-base]      -> localhost/dockline-base:bookworm, localhost/dockline:dev
# Needs root (debootstrap, chroot, podman as root). podman settings this machine needs
# (../shared/design/ENVIRONMENT.md): runc, cgroupfs, no default ulimits; set here through a
# docker/containers.conf unless CONTAINERS_CONF names another.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
base=localhost/dockline-base:bookworm image=localhost/dockline:dev
rebuild=0
[ "${1:-}" = "--rebuild-base" ] && rebuild=1
[ -x build/bin/dockline ] || { echo "images: no build/bin/dockline: run tools/build.sh first" >&2; exit 2; }
work=$(mktemp -d /tmp/dockline-images.XXXXXX)
trap 'umount "$work/rootfs/proc" 2>/dev/null || true; rm -rf "$work"' EXIT

if command -v podman >/dev/null 2>&1; then
  engine=podman
  export CONTAINERS_CONF="${CONTAINERS_CONF:-$root/docker/containers.conf}"
elif command -v docker >/dev/null 2>&1; then
  engine=docker
else
  echo "images: neither podman nor docker is installed (apt-get install podman runc debootstrap)" >&2
  exit 2
fi

if [ "$rebuild" = 1 ] || ! $engine image inspect "$base" >/dev/null 2>&1; then
  command -v debootstrap >/dev/null 2>&1 || { echo "images: debootstrap is not installed" >&2; exit 2; }
  echo "images: base $base from Debian's archive (debootstrap, then apt-get in a chroot)"
  debootstrap --variant=minbase bookworm "$work/rootfs" http://deb.debian.org/debian > "$work/debootstrap.log" 2>&1 ||
    { tail -5 "$work/debootstrap.log" >&2; exit 1; }
  cp /etc/resolv.conf "$work/rootfs/etc/resolv.conf"
  mount --bind /proc "$work/rootfs/proc"
  mapfile -t pkgs < <(grep -v '^#' docker/runtime-packages.txt | grep -v '^$')
  chroot "$work/rootfs" /bin/sh -c "apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends ${pkgs[*]} && apt-get clean" \
    > "$work/apt.log" 2>&1 || { tail -5 "$work/apt.log" >&2; exit 1; }
  umount "$work/rootfs/proc"
  rm -rf "$work/rootfs/var/lib/apt/lists/"*
  tar -C "$work/rootfs" -c . | $engine import - "$base" > "$work/import.log" 2>&1 || { tail -5 "$work/import.log" >&2; exit 1; }
fi

echo "images: $image from build/ and $base"
ctx="$work/context"
mkdir -p "$ctx/stage/bin" "$ctx/stage/lib/dockline" "$ctx/stage/share"
cp build/bin/dockline "$ctx/stage/bin/"
cp -a build/lib/*.so* "$ctx/stage/lib/"
cp -a build/lib/dockline/*.so "$ctx/stage/lib/dockline/"
cp -a bringup config "$ctx/stage/share/"
cp docker/Dockerfile "$ctx/"
pull=()
[ "$engine" = podman ] && pull=(--pull=never)
$engine build "${pull[@]}" -q -t "$image" "$ctx" >/dev/null
# It runs: every component type registers in the image.
n=$($engine run --rm --network none "$image" component list | wc -l)
[ "$n" -gt 10 ] || { echo "images: $image lists $n component types" >&2; exit 1; }
size=$($engine image inspect --format '{{.Size}}' "$image")
echo "images base=$base image=$image components=$n size_mb=$((size / 1000000))"
