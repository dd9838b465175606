#pragma once
// Process-wide runtime settings of the CDM programs (docs: PERFORMANCE.md).

#include <string>

namespace cdm::experiments {

// What tune_runtime() chose, for logs and benchmark reports.
struct RuntimeSettings {
  std::string allocator;    // "jemalloc (no decay purging)" or "glibc (raised mmap/trim thresholds)"
  std::string blas_kernel;  // OpenBLAS core name in use, or "" when the BLAS is not OpenBLAS
};

// Call first thing in main, before any tensor is made.
// - Allocator: keeps freed tensor buffers mapped instead of returning them to the OS. glibc
//   malloc otherwise mmaps/munmaps every large buffer; jemalloc's time-based decay purging
//   otherwise costs about half of an ensemble update in page faults. An explicit MALLOC_CONF
//   in the environment is respected.
// The BLAS kernel set is reported, not changed.
RuntimeSettings tune_runtime();

// The settings made by the last tune_runtime() call (empty strings before it).
const RuntimeSettings& runtime_settings();

}  // namespace cdm::experiments
