#include "experiments/runtime.h"

#include <dlfcn.h>
#include <malloc.h>

#include <cstdlib>
#include <initializer_list>
#include <string>

namespace cdm::experiments {
namespace {

RuntimeSettings g_settings;

// jemalloc's mallctl, when jemalloc is the process allocator.
using Mallctl = int (*)(const char*, void*, size_t*, void*, size_t);

std::string tune_allocator() {
  if (auto* mallctl = reinterpret_cast<Mallctl>(dlsym(RTLD_DEFAULT, "mallctl"))) {
    if (std::getenv("MALLOC_CONF") != nullptr) return "jemalloc (MALLOC_CONF from the environment)";
    ssize_t never = -1;
    bool ok = mallctl("arenas.dirty_decay_ms", nullptr, nullptr, &never, sizeof never) == 0 &&
              mallctl("arenas.muzzy_decay_ms", nullptr, nullptr, &never, sizeof never) == 0;
    // Arenas already in use (those not yet initialised take the defaults above when made).
    unsigned arenas = 0;
    size_t size = sizeof arenas;
    ok = ok && mallctl("arenas.narenas", &arenas, &size, nullptr, 0) == 0;
    for (unsigned i = 0; ok && i < arenas; ++i) {
      for (const char* key : {"dirty_decay_ms", "muzzy_decay_ms"}) {
        const std::string name = "arena." + std::to_string(i) + "." + key;
        mallctl(name.c_str(), nullptr, nullptr, &never, sizeof never);
      }
    }
    return ok ? "jemalloc (no decay purging)" : "jemalloc (decay settings refused; defaults)";
  }
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
  return "glibc (raised mmap/trim thresholds)";
}

// The OpenBLAS kernel set in use ("" when the BLAS is not OpenBLAS). It is left as OpenBLAS chose
// it (or as OPENBLAS_CORETYPE forces it): some OpenBLAS builds compute wrong results with kernels
// their own CPU detection did not pick.
std::string blas_kernel() {
  using CoreName = char* (*)();
  auto* corename = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  return corename == nullptr ? "" : corename();
}

}  // namespace

RuntimeSettings tune_runtime() {
  g_settings.allocator = tune_allocator();
  g_settings.blas_kernel = blas_kernel();
  return g_settings;
}

const RuntimeSettings& runtime_settings() { return g_settings; }

}  // namespace cdm::experiments
