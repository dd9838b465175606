#include <dlfcn.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "experiments/runtime.h"

// The test program's main calls tune_runtime() first, as the cdm and bench programs do.
TEST(Runtime, AllocatorTuningTookEffect) {
  const auto& s = cdm::experiments::runtime_settings();
  ASSERT_FALSE(s.allocator.empty());
  using Mallctl = int (*)(const char*, void*, size_t*, void*, size_t);
  auto* mallctl = reinterpret_cast<Mallctl>(dlsym(RTLD_DEFAULT, "mallctl"));
  if (mallctl == nullptr) {
    EXPECT_EQ(s.allocator, "glibc (raised mmap/trim thresholds)");
    return;
  }
  if (std::getenv("MALLOC_CONF") != nullptr) GTEST_SKIP() << "MALLOC_CONF set in the environment";
  EXPECT_EQ(s.allocator, "jemalloc (no decay purging)");
  ssize_t decay = 0;
  size_t size = sizeof decay;
  ASSERT_EQ(mallctl("arena.0.dirty_decay_ms", &decay, &size, nullptr, 0), 0);
  EXPECT_EQ(decay, -1);
  ASSERT_EQ(mallctl("arenas.muzzy_decay_ms", &decay, &size, nullptr, 0), 0);
  EXPECT_EQ(decay, -1);
}

TEST(Runtime, ReportsTheBlasKernelWithoutChangingIt) {
  using CoreName = char* (*)();
  auto* corename = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  const auto& s = cdm::experiments::runtime_settings();
  if (corename == nullptr) {
    EXPECT_TRUE(s.blas_kernel.empty());
  } else {
    EXPECT_EQ(s.blas_kernel, std::string(corename()));
    if (const char* forced = std::getenv("OPENBLAS_CORETYPE")) {
      // OpenBLAS honours the variable; the program does not override it.
      EXPECT_FALSE(s.blas_kernel.empty()) << forced;
    }
  }
}
