#!/bin/sh
# Install the Debian packages bodyflight needs, when missing.
# As root: installs them with apt-get.  Otherwise: prints the exact command.
#   tests/deps.sh          what building, the demo and the pipeline need
#   tests/deps.sh --test   also what the tests need: Slurm and munge (the
#                          job-array test starts a one-node cluster) and
#                          Chromium (the HTML pages are checked in it)
set -eu
PKGS="build-essential pkg-config libhdf5-dev hdf5-tools liblapacke-dev libopenblas-dev libyaml-dev libxml2-dev libxxhash-dev gnuplot-nox time locales"
[ "${1:-}" = --test ] && PKGS="$PKGS slurm-wlm munge chromium"
missing=""
for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
    echo "deps: installing$missing" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends $missing >/dev/null
else
    echo "deps: missing Debian packages:$missing" >&2
    echo "deps: run:  sudo apt-get install -y$missing" >&2
    exit 1
fi
