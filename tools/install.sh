#!/usr/bin/env bash
# Install lcfilm on a Debian 12 or 13 machine from this source tree: the exact steps the Dockerfile
# and the Debian 13 chroot test (tools/debian13-chroot.sh) run, and what `make setup` does after
# make itself is there.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-debian.sh make ca-certificates
make setup
