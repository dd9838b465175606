// Entry point of the benchmark programs: the same runtime tuning and thread
// count as the `cdm` program; `--device=cuda[:N]` runs the learning benchmarks on a GPU.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <exception>

#include "bench/bench_device.h"
#include "cdm/core/device.h"
#include "cdm/core/logging.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/vector_path.h"
#include "experiments/runtime.h"

int main(int argc, char** argv) {
  const auto runtime = cdm::experiments::tune_runtime();
  cdm::init_logging("warn");
  cdm::set_threads(1);
  benchmark::AddCustomContext("allocator", runtime.allocator);
  benchmark::AddCustomContext("blas_kernel", runtime.blas_kernel.empty() ? "not OpenBLAS" : runtime.blas_kernel);
  try {
    cdm::bench::select_device_from_args(argc, argv);
    cdm::nn::check_gemm_environment();
    cdm::nn::check_vector_environment();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  benchmark::AddCustomContext("device", cdm::bench::device_spec());
  benchmark::AddCustomContext("gemm", cdm::nn::to_string(cdm::nn::gemm_backend()));
  benchmark::AddCustomContext("cpu_model", cdm::nn::cpu_model());
  benchmark::AddCustomContext("cpu_extensions", cdm::nn::cpu_vector_extensions());
  benchmark::AddCustomContext("vector_path", cdm::nn::to_string(cdm::nn::vector_path()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
