#pragma once
// The benchmark report: Google Benchmark's JSON output (`cdm_bench --benchmark_out=...`) and,
// optionally, the PyTorch-Python peer's timings, turned into a Markdown table of the ratios the
// performance targets are stated in (docs: PERFORMANCE.md).

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cdm::experiments {

// One line of the peer script: "<what> n=<n> m=<m> ...: <ms> ms/update".
struct PeerTiming {
  std::string what;  // ensemble_update | sac_update
  int n = 0, m = 0;
  double ms = 0.0;
};

// Parses the peer's output; lines that are not timings are skipped. A timing line that does not
// parse throws InputError naming it.
std::vector<PeerTiming> parse_peer_output(std::istream& in);

// Benchmark name → {real time in ms, items per second (0 when absent)}, from the JSON
// results (iteration runs only; aggregates are skipped). Malformed results throw InputError.
struct BenchTiming {
  double ms = 0.0;
  double items_per_second = 0.0;
  double flops = 0.0;  // the counter `flops` (floating-point operations per iteration) where there is one
  std::map<std::string, double> counters;  // every numeric counter (Google Benchmark writes them beside the times)
};
std::map<std::string, BenchTiming> bench_timings(const nlohmann::json& results);

// The Markdown report: the machine and runtime context, the target ratios that the results hold
// the numbers for (rows whose benchmarks are missing are left out), and every benchmark's time.
std::string bench_report_markdown(const nlohmann::json& results, const std::vector<PeerTiming>& peer);

}  // namespace cdm::experiments
