#pragma once
// The device the benchmarks run on: the CPU unless `cdm_bench --device=cuda[:N]` (or `--device cuda`)
// asks for a GPU. On CUDA every timed iteration ends with a device synchronisation, so that a
// benchmark's time holds the kernels it launched and not only their launches.

#include <string>

#include <torch/types.h>

namespace cdm::bench {

// Removes `--device=SPEC` / `--device SPEC` from argv (before Google Benchmark reads it) and selects
// that device through cdm::parse_device; throws cdm::ConfigError for an unknown or absent device.
void select_device_from_args(int& argc, char** argv);

torch::Device device();
// "cpu", "cuda", "cuda:1": the RunConfig spelling of device().
std::string device_spec();
// Waits for the device's queued work (a no-op on the CPU).
void sync();

}  // namespace cdm::bench
