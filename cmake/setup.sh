#!/usr/bin/env bash
# Installs exactly the Debian 12 packages CDM needs that are missing. Idempotent.
# `--sanitizers` adds what the sanitizer and fuzzing build needs (clang with libFuzzer and the
# sanitizer runtimes).
set -euo pipefail

packages=(
  build-essential cmake ccache
  libtorch-dev libdnnl-dev libmujoco-dev libqhull-dev libeigen3-dev
  libfmt-dev libspdlog-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenblas0-pthread libjemalloc-dev gnuplot-nox zlib1g-dev libboost-dev
  doxygen
  libcairo2-dev libegl-dev libegl-mesa0 libgl1-mesa-dri ffmpeg protobuf-compiler
)
case "${1:-}" in
  --sanitizers) packages+=(clang-14 libclang-rt-14-dev) ;;
  "") ;;
  *) echo "setup: error: unknown option '$1' (the one option is --sanitizers)" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing missing packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "setup: error: packages missing (${missing[*]}) and not running as root (no sudo)" >&2
    exit 1
  fi
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
if ! $SUDO apt-get update -q; then
  echo "setup: error: 'apt-get update' failed; check the network or the package sources" >&2
  exit 1
fi
if ! $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"; then
  echo "setup: error: could not install: ${missing[*]}" >&2
  exit 1
fi
echo "setup: done"
