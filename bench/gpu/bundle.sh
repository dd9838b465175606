#!/usr/bin/env bash
# Downloads the Debian 12 packages that bench/gpu/run.sh unpacks on a GPU machine (whose image has
# PyTorch 2.x with CUDA, its LibTorch, CMake and nvcc, but none of CDM's other libraries and no
# network) into bench/gpu/debs/ (ignored by git; ≈ 7 MB). Run it here, then take bench/gpu/debs along.
set -euo pipefail
cd "$(dirname "$0")"
packages=(
  # what CDM builds against: headers, CMake configs, link libraries
  libmujoco-dev libqhull-dev libeigen3-dev libfmt-dev libspdlog-dev libyaml-cpp-dev libcli11-dev
  nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev libjemalloc-dev zlib1g-dev
  # their shared libraries
  libmujoco2.2.2 libccd2 liblodepng0 libqhull-r8.0 libqhull8.0 libqhullcpp8.0 libtinyxml2-9 libfmt9
  libspdlog1.10 libyaml-cpp0.7 libbenchmark1debian libjemalloc2
  # Debian 12's C++ runtime, used only where the image's libstdc++ is older (GLIBCXX_3.4.30)
  libstdc++6 libgcc-s1
)
rm -rf debs.part && mkdir debs.part
(cd debs.part && apt-get download "${packages[@]}" 2>&1 | grep -v '^W: Download is performed unsandboxed' || true)
n=$(ls debs.part/*.deb 2>/dev/null | wc -l)
if [ "$n" -ne "${#packages[@]}" ]; then
  echo "bundle: error: downloaded $n of ${#packages[@]} packages into bench/gpu/debs.part (apt-get download failed?)" >&2
  exit 1
fi
rm -rf debs && mv debs.part debs
echo "bundle: $n packages, $(du -sh debs | cut -f1), in bench/gpu/debs"
