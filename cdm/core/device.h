#pragma once
// The one place where the compute device is chosen.

#include <string>

#include <torch/types.h>

namespace cdm {

// Parses "auto", "cpu", "cuda" or "cuda:N". "auto" picks CUDA device 0 when
// available and the CPU otherwise; an explicit CUDA request without CUDA (or
// with N out of range) throws cdm::ConfigError.
torch::Device parse_device(const std::string& spec);

// Sets LibTorch's intra-op thread count (>= 1).
void set_threads(int threads);

}  // namespace cdm
