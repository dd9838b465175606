#!/usr/bin/env bash
# One prepared run on a GPU machine: builds CDM against the image's CUDA LibTorch 2.x and the Debian
# packages of bench/gpu/debs (made here by bench/gpu/bundle.sh, unpacked into a local prefix),
# runs the *_CUDA tests, the update and iteration benchmarks on the GPU and, for comparison, on one CPU
# thread of the same machine, and short CDM training runs on the GPU (Pendulum and HalfCheetah,
# `--preset paper`), within about 10 minutes. Everything lands in $OUT (or bench/gpu/out):
# gpu-results.md (the summary, written as the stages finish), run.log, the benchmark JSON and the runs.
#
#   bash bench/gpu/run.sh                      # on the GPU machine
#   CDM_GPU_DRY_RUN=1 bash bench/gpu/run.sh    # here: the same stages on the CPU with Debian's LibTorch, shortened
#
# Every stage has a time limit; a stage that fails is recorded and the ones that do not need it go on.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
out=${OUT:-$root/bench/gpu/out}
mkdir -p "$out"
res=$out/gpu-results.md
log=$out/run.log
: >"$res"
: >"$log"
dry=${CDM_GPU_DRY_RUN:-0}
jobs=$(nproc)
build=${CDM_GPU_BUILD:-$root/build-gpu}
deps=${CDM_GPU_DEPS:-/tmp/cdm-gpu-deps}
t_start=$(date +%s)

say() { echo "$*" | tee -a "$res"; }
# stage NAME LIMIT_S COMMAND...: runs COMMAND with its output in run.log, records rc and seconds.
stage() {
  local name=$1 limit=$2
  shift 2
  echo "== $name: $*" >>"$log"
  local t0 rc
  t0=$(date +%s)
  timeout --kill-after=10 "$limit" "$@" >>"$log" 2>&1
  rc=$?
  say "- $name: $([ $rc -eq 0 ] && echo ok || echo "FAILED (rc $rc$([ $rc -eq 124 ] && echo ", over ${limit} s"))"), $(($(date +%s) - t0)) s"
  return $rc
}
stop() {
  say ""
  say "**Stopped**: $*; the log's last lines:"
  say '```'
  tail -n 40 "$log" | tee -a "$res"
  say '```'
  exit 1
}

say "# CDM on a GPU machine ($(date -u '+%Y-%m-%d %H:%M UTC'))"
say ""
say "Commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$([ -n "$(git status --porcelain 2>/dev/null)" ] && echo ' (with local changes)'), $jobs CPU cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo)."

# ---- LibTorch and the device
if [ "$dry" = 1 ]; then
  device=cpu
  torch_prefix=${TORCH_PREFIX:-/usr}
  say "Dry run: CPU only, Debian's LibTorch ($torch_prefix); the GPU stages run on the CPU, shortened."
else
  device=cuda
  command -v nvidia-smi >/dev/null && say "GPU: $(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | head -1)"
  torch_info=$(python3 -c 'import torch; print(torch.__version__, torch.version.cuda, int(torch.cuda.is_available()), int(torch.compiled_with_cxx11_abi()), torch.utils.cmake_prefix_path)' 2>>"$log") ||
    stop "python3 cannot import torch"
  read -r torch_version torch_cuda cuda_ok cxx11 torch_prefix <<<"$torch_info"
  say "PyTorch $torch_version (CUDA $torch_cuda), LibTorch at $torch_prefix."
  [ "$cuda_ok" = 1 ] || stop "torch.cuda.is_available() is False"
  [ "$cxx11" = 1 ] || stop "this LibTorch uses the pre-C++11 ABI; Debian's libraries need the C++11 ABI (a cxx11-abi LibTorch is needed)"
  for d in /usr/local/cuda/bin /usr/local/cuda-*/bin; do [ -x "$d/nvcc" ] && export PATH="$PATH:$d" && break; done
  command -v nvcc >/dev/null && say "nvcc: $(nvcc --version | tail -n 2 | head -n 1)"
fi
say ""
say "## Stages"

# ---- The Debian libraries, unpacked into a prefix
debs=("$root"/bench/gpu/debs/*.deb)
[ -f "${debs[0]}" ] || stop "no bench/gpu/debs/*.deb: run bash bench/gpu/bundle.sh on a Debian 12 machine and take the folder along"
# unpack DEPS DEB...: each package into DEPS (the C++ runtime into DEPS/runtime).
unpack() {
  local deps=$1 d dest
  shift
  rm -rf "$deps" && mkdir -p "$deps/runtime"
  for d in "$@"; do
    dest=$deps
    case "$(basename "$d")" in libstdc++6_* | libgcc-s1_*) dest=$deps/runtime ;; esac
    if command -v dpkg-deb >/dev/null; then
      dpkg-deb -x "$d" "$dest" || return 1
    else
      (tmp=$(mktemp -d) && cd "$tmp" && ar x "$d" && tar -xf data.tar.* -C "$dest" && rm -rf "$tmp") || return 1
    fi
  done
  # Debian's CMake files name a few include folders absolutely (/usr/include/libqhull_r/).
  grep -rl --include='*.cmake' 'INTERFACE_INCLUDE_DIRECTORIES.*[";]/usr/' "$deps/usr" |
    xargs -r sed -i "/INTERFACE_INCLUDE_DIRECTORIES/s#\\([\";]\\)/usr/#\\1$deps/usr/#g"
}
stage "unpack ${#debs[@]} Debian packages into $deps" 120 bash -c "$(declare -f unpack); unpack \"\$@\"" unpack "$deps" "${debs[@]}" ||
  stop "unpacking failed"
libdir=$deps/usr/lib/x86_64-linux-gnu
export LD_LIBRARY_PATH=$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
sys_stdcxx=$(/sbin/ldconfig -p 2>/dev/null | awk '/libstdc\+\+\.so\.6 .*x86-64/ {print $NF; exit}')
if [ -n "$sys_stdcxx" ] && ! grep -q GLIBCXX_3.4.30 "$sys_stdcxx"; then
  export LD_LIBRARY_PATH=$deps/runtime/usr/lib/x86_64-linux-gnu:$LD_LIBRARY_PATH
  say "- the image's libstdc++ lacks GLIBCXX_3.4.30: Debian 12's is used"
fi

# ---- Build
build_limit=420
[ "$dry" = 1 ] && build_limit=3600  # two cores here, sixteen there
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
stage configure 180 cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$deps/usr;$torch_prefix" -DCDM_BUILD_TESTS=ON -DCDM_BUILD_BENCH=ON ||
  stop "configure failed"
grep -E "^-- CDM:" "$log" | sed 's/^-- /  - /' | tee -a "$res" >/dev/null
stage "build cdm, cdm_tests, cdm_bench (-j $jobs)" "$build_limit" cmake --build "$build" -j "$jobs" --target cdm cdm_tests cdm_bench ||
  stop "the build failed"
if ldd "$build/bin/cdm" | grep -q "not found"; then stop "unresolved libraries: $(ldd "$build/bin/cdm" | grep 'not found' | tr -s ' \t' ' ')"; fi
bin=$build/bin

# ---- Tests: the GPU ones, then the units that a different LibTorch could change (not Gemm.*: the
# image has no oneDNN library, the layers' products are LibTorch's there)
stage "tests *_CUDA" 180 "$bin/cdm_tests" --gtest_filter='*_CUDA*' --gtest_brief=1
grep -E "^\[  (PASSED|SKIPPED|FAILED) " "$log" | tail -n 20 | sed 's/^/  /' >>"$res"
stage "unit tests (models, contraction, agents) on this LibTorch" 240 "$bin/cdm_tests" \
  --gtest_filter='Sac*:DynamicsEnsemble*:ContractionMetric*:Displacement*:ContractionLoss*:GaussianPolicy*:CdmAgent*:-*_CUDA*' \
  --gtest_brief=1

# ---- Benchmarks: the GPU, then one CPU thread of the same machine
filter='^BM_(EnsembleUpdate|SacUpdate|MetricUpdate|CdmIteration|CdmNoMetricIteration)/'
min_time=2
[ "$dry" = 1 ] && min_time=0.01
stage "benchmarks on $device" 240 "$bin/cdm_bench" --device="$device" --benchmark_filter="$filter" \
  --benchmark_min_time=$min_time --benchmark_out="$out/bench-$device.json" --benchmark_out_format=json
# ---- Training on the device: the paper's protocol, long enough for a rate past the warm-up
pendulum_steps=25000 cheetah_steps=25000
[ "$dry" = 1 ] && pendulum_steps=9000 cheetah_steps=7000
for spec in "pendulum $pendulum_steps 150" "half_cheetah $cheetah_steps 150"; do
  read -r env steps limit <<<"$spec"
  rm -rf "$out/train-$env"
  stage "cdm train --env $env --preset paper --steps $steps --device $device" "$limit" "$bin/cdm" train --env "$env" \
    --algo cdm --preset paper --seed 0 --device "$device" --steps "$steps" --out "$out/train-$env"
done
if [ "$device" = cuda ]; then
  stage "benchmarks on one CPU thread (the same machine)" 200 "$bin/cdm_bench" --device=cpu --benchmark_filter="$filter" \
    --benchmark_min_time=1 --benchmark_out="$out/bench-cpu.json" --benchmark_out_format=json
fi

say ""
python3 "$root/bench/gpu/summarize.py" "$out" "$device" >>"$res" 2>>"$log" || say "(summary failed: see run.log)"
say ""
say "Total: $(($(date +%s) - t_start)) s."
