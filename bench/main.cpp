// Entry point of the benchmark programs: the same allocator tuning and thread
// count as the `cdm` program.

#include <benchmark/benchmark.h>

#include "cdm/core/device.h"
#include "cdm/core/logging.h"
#include "experiments/runtime.h"

int main(int argc, char** argv) {
  cdm::experiments::tune_allocator();
  cdm::init_logging("warn");
  cdm::set_threads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
