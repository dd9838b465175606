#pragma once
// The benchmarks' smoke mode (CDM_BENCH_SMOKE=1, as the test `bench.smoke` runs them): every
// benchmark once at its smallest size, so that a smoke run checks that each still builds its setup
// and runs its timed code in seconds, not that it measures anything. The learning benchmarks shrink
// their schedules (warm-up, iteration, updates, rollouts, model fits, planner) through
// shrink_for_smoke; the ones that ask for a minimum time ask for almost none.

#include "cdm/agents/run_config.h"

namespace cdm::bench {

// Whether CDM_BENCH_SMOKE is set to anything but "" or "0" (read once; callable during static
// initialisation, where the benchmarks register).
bool smoke();

// In smoke mode: lowers the schedule keys of `config` that it has to small values (never raises
// one, leaves a 0 that means "off" or "automatic" alone). Otherwise nothing.
void shrink_for_smoke(agents::RunConfig& config);

// `seconds`, or the least Google Benchmark accepts in smoke mode.
double min_time(double seconds);

// Env steps a benchmark times: `steps`, or a tenth of it (at least 1) in smoke mode.
int64_t timed_steps(int64_t steps);

}  // namespace cdm::bench
