#pragma once
// A fuzz target: one input, checked for crashes, leaks, hangs and broken invariants. Expected
// rejections (cdm::Error with a message) are not findings; anything else escaping, a sanitizer
// report or a failed FUZZ_CHECK is.
//
// Built against libFuzzer (clang, CDM_FUZZ=ON: coverage-guided) or against standalone_main.cpp
// (any compiler: the corpus replayed, then random mutations of it for -max_total_time seconds).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "cdm/core/logging.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

// Aborts with a message when an invariant of the code under test fails.
#define FUZZ_CHECK(cond)                                                           \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                \
    }                                                                              \
  } while (0)

// Turns CDM's log off, once per process (targets run millions of inputs).
inline void silence_logging() {
  static const bool done = (cdm::init_logging("off"), true);
  (void)done;
}
