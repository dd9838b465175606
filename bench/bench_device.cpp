#include "bench/bench_device.h"

#include <cstring>

#include <torch/cuda.h>

#include "cdm/core/device.h"
#include "cdm/core/error.h"

namespace cdm::bench {
namespace {
torch::Device g_device(torch::kCPU);
}

void select_device_from_args(int& argc, char** argv) {
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const char* arg = argv[i];
    if (std::strncmp(arg, "--device=", 9) == 0) {
      g_device = parse_device(arg + 9);
    } else if (std::strcmp(arg, "--device") == 0) {
      if (i + 1 >= argc) throw ConfigError("--device needs a value: cpu | cuda[:N]");
      g_device = parse_device(argv[++i]);
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  argv[argc] = nullptr;
}

torch::Device device() { return g_device; }

std::string device_spec() { return g_device.str(); }

void sync() {
  if (g_device.is_cuda()) torch::cuda::synchronize(g_device.index());
}

}  // namespace cdm::bench
