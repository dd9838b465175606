#!/usr/bin/env bash
# The vector paths' copies of every hand-written loop (CDM_VECTOR_KERNEL, cdm/nn/vector_path.h), read
# from the built library's disassembly: per copy, the instructions on 512-bit (zmm) and 256-bit (ymm)
# registers and the scalar single-precision arithmetic (…ss). A copy that vectorises shows zmm (avx512)
# or ymm (avx2) work and few scalar operations; one that does not shows the reverse.
#
#   bench/vector_report.sh [build-dir]          (default: build)
set -euo pipefail
build=${1:-build}
libs=$(find "$build" -name 'libcdm_lib.a' -o -name 'libcdm_baselines.a' | sort)
if [ -z "$libs" ]; then
  echo "vector_report: no libcdm_lib.a under '$build' (build first: make build)" >&2
  exit 1
fi
printf '%-28s %-9s %6s %6s %8s\n' kernel path zmm ymm scalar
for lib in $libs; do
  objdump -d --no-show-raw-insn -C "$lib" | awk '
    function flush() {
      if (name != "") printf "%-28s %-9s %6d %6d %8d\n", name, path, zmm, ymm, scalar
      name = ""
    }
    /^[0-9a-f]+ <.*>:$/ {
      flush()
      if (match($0, /[A-Za-z0-9_]+_(avx512|avx2|baseline)\(/)) {
        sym = substr($0, RSTART, RLENGTH - 1)
        n = split(sym, parts, "_")
        path = parts[n]
        name = substr(sym, 1, length(sym) - length(path) - 1)
        zmm = ymm = scalar = 0
      }
      next
    }
    name != "" && /^ *[0-9a-f]+:/ {
      if ($0 ~ /%zmm/) zmm++
      else if ($0 ~ /%ymm/) ymm++
      if ($0 ~ /[ \t]v?(add|sub|mul|div|max|min|sqrt|fmadd[0-9]*|fnmadd[0-9]*)ss[ \t]/) scalar++
    }
    END { flush() }'
done | sort -u
