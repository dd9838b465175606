#include "cdm/core/device.h"

#include <dlfcn.h>

#include <torch/cuda.h>
#include <ATen/Parallel.h>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm {

torch::Device parse_device(const std::string& spec) {
  if (spec == "cpu") return torch::Device(torch::kCPU);
  if (spec == "auto") {
    return torch::cuda::is_available() ? torch::Device(torch::kCUDA, 0) : torch::Device(torch::kCPU);
  }
  if (spec == "cuda" || spec.rfind("cuda:", 0) == 0) {
    int index = 0;
    if (spec.size() > 5) {
      const std::string num = spec.substr(5);
      size_t used = 0;
      try {
        index = std::stoi(num, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != num.size() || index < 0) {
        throw ConfigError(fmt::format("device '{}': expected cuda:N with N a non-negative integer", spec));
      }
    }
    if (!torch::cuda::is_available()) {
      throw ConfigError(fmt::format(
          "device '{}' requested but CUDA is not available (this LibTorch build or machine has no GPU); "
          "use --device cpu or auto",
          spec));
    }
    const int count = static_cast<int>(torch::cuda::device_count());
    if (index >= count) {
      throw ConfigError(fmt::format("device '{}': only {} CUDA device(s) present", spec, count));
    }
    return torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(index));
  }
  throw ConfigError(fmt::format("device '{}': expected one of auto, cpu, cuda, cuda:N", spec));
}

void set_threads(int threads) {
  if (threads < 1) throw ConfigError(fmt::format("threads = {}: must be >= 1", threads));
  at::set_num_threads(threads);
  // Debian's LibTorch calls the system BLAS; OpenBLAS keeps its own thread pool, sized to the
  // machine unless told otherwise, which oversubscribes the cores next to LibTorch's threads.
  using SetBlasThreads = void (*)(int);
  if (auto* set_blas = reinterpret_cast<SetBlasThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    set_blas(threads);
  }
}

}  // namespace cdm
