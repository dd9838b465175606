#include "experiments/runtime.h"

#include <malloc.h>

namespace cdm::experiments {

void tune_allocator() {
#ifndef CDM_HAVE_JEMALLOC
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
#endif
}

}  // namespace cdm::experiments
