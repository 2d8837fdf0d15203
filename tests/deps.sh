#!/bin/sh
# Install what bodyflight needs, when missing.
#   Debian packages: as root installs them with apt-get; otherwise prints
#   the exact command.  --bench: also those of `make bench`.
#   The BIDS validator (npm package bids-validator, pinned below) for the
#   export tests: into build/deps/bids-validator (no root needed).
#   tests/deps.sh --test (what `make test` runs) also installs what only
#   the tests need: Slurm and munge (the job-array test starts a one-node
#   cluster) and Chromium (the HTML pages are checked in it).
set -eu
cd "$(dirname "$0")/.."
PKGS="build-essential pkg-config libhdf5-dev hdf5-tools liblapacke-dev libopenblas-dev libyaml-dev libxml2-dev libxxhash-dev libjansson-dev libdeflate-dev libgsl-dev gnuplot-nox time locales"
# make bench also runs a Python peer of the importer (tests/bench_import.py)
[ "${1:-}" = --bench ] && PKGS="$PKGS python3-numpy"
[ "${1:-}" = --test ] && PKGS="$PKGS slurm-wlm munge chromium"
missing=""
for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
# Node.js and npm run the BIDS validator.  Any node >= 18 will do (Debian
# 12's nodejs is 18), so look for the commands, not for Debian's packages:
# another node distribution that provides them must not be replaced.
command -v node >/dev/null 2>&1 || missing="$missing nodejs"
command -v npm >/dev/null 2>&1 || missing="$missing npm"
if [ -n "$missing" ]; then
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
fi

# bids-validator 1.15.0, the newest release on npm, knows the Motion-BIDS
# `motion` datatype (its file rules name motion/..._tracksys-<label>_motion
# .tsv, _channels.tsv and _motion.json; its motion.json schema requires
# TaskName and SamplingFrequency); tests/export_test.sh checks both.  The
# package ships its command line bundled in dist/, so the package alone
# runs: `npm pack` fetches it (20 MB, seconds) where `npm install` would
# also pull its 700 MB of declared build-time dependencies (minutes).
BV_VERSION=1.15.0
BV_DIR=build/deps/bids-validator
BV_PKG=$BV_DIR/node_modules/bids-validator/package.json
if ! grep -q "\"version\": \"$BV_VERSION\"" "$BV_PKG" 2>/dev/null; then
    echo "deps: fetching bids-validator $BV_VERSION (npm)" >&2
    mkdir -p build/deps
    tmp=$(mktemp -d build/deps/.bv.XXXXXX)
    trap 'rm -rf "$tmp"' EXIT
    (cd "$tmp" && npm pack --silent "bids-validator@$BV_VERSION" >/dev/null)
    mkdir -p "$tmp/node_modules"
    tar -xzf "$tmp/bids-validator-$BV_VERSION.tgz" -C "$tmp/node_modules"
    mv "$tmp/node_modules/package" "$tmp/node_modules/bids-validator"
    got=$(node "$tmp/node_modules/bids-validator/bin/bids-validator" --version)
    if [ "$got" != "$BV_VERSION" ]; then
        echo "deps: bids-validator says version '$got', expected $BV_VERSION" >&2
        exit 1
    fi
    rm -rf "$BV_DIR"
    mkdir -p "$BV_DIR"
    mv "$tmp/node_modules" "$BV_DIR/"
fi
