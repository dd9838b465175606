#pragma once
// Process-wide runtime settings of the CDM programs.

namespace cdm::experiments {

// Keeps freed tensor buffers in the heap instead of returning each to the OS
// (glibc malloc otherwise mmaps/munmaps every large buffer). A no-op when
// jemalloc is the allocator.
void tune_allocator();

}  // namespace cdm::experiments
