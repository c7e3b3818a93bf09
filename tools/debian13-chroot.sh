#!/usr/bin/env bash
# Test lcfilm on Debian 13 (dolfinx 0.9.0, PETSc 3.22) without Docker: build a trixie root with
# debootstrap (once; reused while it exists), copy this source tree into it, install with
# tools/install.sh (the Dockerfile's steps) and run the test suite inside it with chroot.
#
#   bash tools/debian13-chroot.sh            # build or reuse the root, install, run `make test`
#   LCFILM_CHROOT=/path bash tools/debian13-chroot.sh
#   bash tools/debian13-chroot.sh make demo  # any command instead of the tests
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=${LCFILM_CHROOT:-/var/tmp/lcfilm-trixie}
MIRROR=${LCFILM_DEBIAN_MIRROR:-http://deb.debian.org/debian}
COMMAND=("$@")
[ ${#COMMAND[@]} -gt 0 ] || COMMAND=(make test)
start=$(date +%s)

if [ "$(id -u)" -ne 0 ]; then
  echo "debian13-chroot: needs root (debootstrap, mount, chroot)" >&2
  exit 2
fi
bash tools/install-debian.sh debootstrap rsync
if [ ! -x "$ROOT/usr/bin/apt-get" ]; then
  echo "debian13-chroot: debootstrap trixie into $ROOT"
  rm -rf "$ROOT"
  debootstrap --variant=minbase trixie "$ROOT" "$MIRROR" > "$ROOT.debootstrap.log" 2>&1 || {
    tail -20 "$ROOT.debootstrap.log" >&2; exit 1; }
fi
grep -q 'VERSION_ID="13"' "$ROOT/etc/os-release" || { echo "debian13-chroot: $ROOT is not Debian 13" >&2; exit 1; }

mounts=()
cleanup() {
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[$i]}" 2>/dev/null || true; done
}
trap cleanup EXIT
for fs in proc sys dev dev/pts dev/shm; do
  mkdir -p "$ROOT/$fs"
  mountpoint -q "$ROOT/$fs" || { mount --bind "/$fs" "$ROOT/$fs"; mounts+=("$ROOT/$fs"); }
done
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"

# The tracked files only (a clean tree, as a Docker build context would be).
mkdir -p "$ROOT/opt/lcfilm"
git ls-files -z | rsync -a --delete --from0 --files-from=- ./ "$ROOT/opt/lcfilm/src.new/"
rsync -a --delete "$ROOT/opt/lcfilm/src.new/" "$ROOT/opt/lcfilm/src/"
rm -rf "$ROOT/opt/lcfilm/src.new"

env_vars=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8
          DEBIAN_FRONTEND=noninteractive PYVISTA_OFF_SCREEN=true
          OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
echo "debian13-chroot: installing (tools/install.sh)"
chroot "$ROOT" /usr/bin/env -i "${env_vars[@]}" bash -c "cd /opt/lcfilm/src && bash tools/install.sh"
installed=$(date +%s)
echo "debian13-chroot: running: ${COMMAND[*]}"
chroot "$ROOT" /usr/bin/env -i "${env_vars[@]}" bash -c "cd /opt/lcfilm/src && $(printf '%q ' "${COMMAND[@]}")"
end=$(date +%s)
echo "debian13-chroot: install $((installed - start)) s, ${COMMAND[*]} $((end - installed)) s"
