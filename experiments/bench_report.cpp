#include "experiments/bench_report.h"

#include <istream>
#include <regex>
#include <set>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::experiments {
namespace {

double to_ms(double value, const std::string& unit) {
  if (unit == "ns") return value * 1e-6;
  if (unit == "us") return value * 1e-3;
  if (unit == "ms") return value;
  if (unit == "s") return value * 1e3;
  throw InputError(fmt::format("benchmark results: unknown time unit '{}'", unit));
}

std::string context_value(const nlohmann::json& ctx, const char* key) {
  if (!ctx.contains(key)) return "?";
  const auto& v = ctx.at(key);
  return v.is_string() ? v.get<std::string>() : v.dump();
}

struct Row {
  std::string what, value, target;
};

}  // namespace

std::vector<PeerTiming> parse_peer_output(std::istream& in) {
  static const std::regex timing(R"(^(\w+) n=(\d+) m=(\d+)[^:]*: ([0-9.eE+-]+) ms/update\s*$)");
  std::vector<PeerTiming> r;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("ms/update") == std::string::npos) continue;
    std::smatch m;
    if (!std::regex_match(line, m, timing)) throw InputError(fmt::format("peer output: cannot read '{}'", line));
    r.push_back({m[1], std::stoi(m[2]), std::stoi(m[3]), std::stod(m[4])});
  }
  return r;
}

std::map<std::string, BenchTiming> bench_timings(const nlohmann::json& results) {
  if (!results.is_object() || !results.contains("benchmarks") || !results["benchmarks"].is_array()) {
    throw InputError("benchmark results: no 'benchmarks' array (not Google Benchmark JSON output?)");
  }
  std::map<std::string, BenchTiming> r;
  for (const auto& b : results["benchmarks"]) {
    if (b.value("run_type", "iteration") != "iteration") continue;
    if (!b.contains("name") || !b.contains("real_time") || !b.contains("time_unit")) {
      throw InputError(fmt::format("benchmark results: entry without name, real_time or time_unit: {}", b.dump()));
    }
    BenchTiming t;
    t.ms = to_ms(b["real_time"].get<double>(), b["time_unit"].get<std::string>());
    t.items_per_second = b.value("items_per_second", 0.0);
    t.flops = b.value("flops", 0.0);
    static const std::set<std::string> fields{"real_time", "cpu_time", "iterations", "repetitions",
                                              "repetition_index", "threads", "family_index",
                                              "per_family_instance_index"};
    for (const auto& [key, value] : b.items()) {
      if (value.is_number() && fields.count(key) == 0) t.counters[key] = value.get<double>();
    }
    // Run options that Google Benchmark appends to a name (`Iterations(1)`, `MinTime(3)`, `UseManualTime()`)
    // are not part of what is measured.
    static const std::regex options(R"(/(iterations:\d+|min_time:[0-9.]+|manual_time|real_time|process_time))");
    r[std::regex_replace(b["name"].get<std::string>(), options, "")] = t;
  }
  return r;
}

std::string bench_report_markdown(const nlohmann::json& results, const std::vector<PeerTiming>& peer) {
  const auto t = bench_timings(results);
  const auto& ctx = results.contains("context") ? results["context"] : nlohmann::json::object();
  auto has = [&](const std::string& name) { return t.count(name) > 0; };
  std::vector<Row> rows;

  for (const char* env : {"pendulum", "half_cheetah"}) {
    const std::string cdm = fmt::format("BM_CdmIteration/{}", env);
    const std::string bare = fmt::format("BM_CdmNoMetricIteration/{}", env);
    // The ratio's arithmetic floor: the GEMM FLOPs of one iteration with and without the contraction
    // machinery (both recorded by BM_GemmRate/cdm_*iteration), the ratio at equal GEMM efficiency.
    const std::string floor_cdm = fmt::format("BM_GemmRate/cdm_iteration/{}", env);
    const std::string floor_bare = fmt::format("BM_GemmRate/cdm_no_metric_iteration/{}", env);
    std::string target = "within 5 % of its arithmetic floor (BM_GemmRate/cdm_*iteration not run)";
    if (has(floor_cdm) && has(floor_bare) && t.at(floor_bare).flops > 0 && t.at(floor_bare).ms > 0) {
      const double floor = t.at(floor_cdm).flops / t.at(floor_bare).flops;
      target = fmt::format(
          "≤ {:.3f}: 1.05 × the arithmetic floor {:.3f} ({:.1f} / {:.1f} GFLOP of GEMM; the products "
          "alone take {:.3f}x)",
          1.05 * floor, floor, t.at(floor_cdm).flops * 1e-9, t.at(floor_bare).flops * 1e-9,
          t.at(floor_cdm).ms / t.at(floor_bare).ms);
    }
    // Both timed alternately in one benchmark (BM_CdmIterationPair), or, in older results, one
    // benchmark each.
    const std::string pair = fmt::format("BM_CdmIterationPair/{}", env);
    double with_ms = 0.0, without_ms = 0.0;
    const char* how = "";
    if (has(pair) && t.at(pair).counters.count("cdm_ms") && t.at(pair).counters.count("no_metric_ms")) {
      with_ms = t.at(pair).counters.at("cdm_ms");
      without_ms = t.at(pair).counters.at("no_metric_ms");
      how = ", alternating";
    } else if (has(cdm) && has(bare)) {
      with_ms = t.at(cdm).ms;
      without_ms = t.at(bare).ms;
    }
    if (with_ms > 0 && without_ms > 0) {
      rows.push_back({fmt::format("CDM / CDM without metric and contraction term, iteration time, {}", env),
                      fmt::format("{:.3f} ({:.0f} ms / {:.0f} ms{})", with_ms / without_ms, with_ms, without_ms, how),
                      target});
    }
  }
  // Each algorithm as published, per 1,000 env steps (the paper's Table 3 on an RTX 3090 gives
  // MBPO 1.62x SAC and CDM 1.23x MBPO over 500k steps).
  for (const char* env : {"pendulum", "half_cheetah"}) {
    const std::string cdm = fmt::format("BM_TrainSteps/cdm/{}", env);
    const std::string mbpo = fmt::format("BM_TrainSteps/mbpo/{}", env);
    const std::string sac = fmt::format("BM_TrainSteps/sac/{}", env);
    if (has(cdm) && has(mbpo)) {
      rows.push_back({fmt::format("CDM / MBPO, training time per 1,000 env steps at their presets, {}", env),
                      fmt::format("{:.4g} ({:.4g} s / {:.4g} s)", t.at(cdm).ms / t.at(mbpo).ms, t.at(cdm).ms / 1e3,
                                  t.at(mbpo).ms / 1e3),
                      "≤ 1.23 (paper, RTX 3090: 1.23)"});
    }
    if (has(mbpo) && has(sac)) {
      rows.push_back({fmt::format("MBPO / SAC, training time per 1,000 env steps at their presets, {}", env),
                      fmt::format("{:.4g} ({:.4g} s / {:.4g} s)", t.at(mbpo).ms / t.at(sac).ms, t.at(mbpo).ms / 1e3,
                                  t.at(sac).ms / 1e3),
                      "paper, RTX 3090: 1.62"});
    }
  }
  // Each update against its GEMM floor: the same products alone (BM_GemmRate replays them).
  for (const auto& [update, bench, target] :
       {std::tuple<const char*, const char*, const char*>{"ensemble", "BM_EnsembleUpdate/{}/{}", "≤ 1.5"},
        {"sac", "BM_SacUpdate/n:{}/m:{}", "≤ 2"},
        {"metric", "BM_MetricUpdate/{}", ""},
        {"stability", "BM_StabilityTerm/jvp/{}", ""}}) {
    for (const auto& [n, m] : {std::pair<int, int>{17, 6}, {3, 1}}) {
      const std::string name = fmt::format(fmt::runtime(bench), n, m);
      const std::string floor = fmt::format("BM_GemmRate/{}/{}/{}", update, n, m);
      if (!has(name) || !has(floor)) continue;
      rows.push_back(
          {fmt::format("{} / its GEMM floor, n={} m={}",
                       std::string(update) == "stability" ? "stability term" : update + std::string(" update"), n, m),
           fmt::format("{:.2f} ({:.2f} ms / {:.2f} ms)", t.at(name).ms / t.at(floor).ms, t.at(name).ms, t.at(floor).ms),
           n == 17 ? target : ""});
    }
  }
  // The GEMM libraries on the updates' products: OpenBLAS (with the kernels the environment
  // selects) and Eigen against oneDNN, which the layers use.
  for (const char* update : {"ensemble", "sac"}) {
    const std::string onednn = fmt::format("BM_GemmLibrary/onednn_{}/17/6", update);
    if (!has(onednn)) continue;
    for (const char* library : {"openblas", "eigen"}) {
      const std::string other = fmt::format("BM_GemmLibrary/{}_{}/17/6", library, update);
      if (!has(other)) continue;
      rows.push_back({fmt::format("{} / oneDNN GEMM time, the {} update's products", library, update),
                      fmt::format("{:.2f} ({:.2f} ms / {:.2f} ms)", t.at(other).ms / t.at(onednn).ms, t.at(other).ms,
                                  t.at(onednn).ms),
                      "oneDNN is used where ≥ 1.2"});
    }
  }
  for (const char* env : {"reacher", "half_cheetah", "walker2d"}) {
    const std::string e = fmt::format("BM_EnvStep/{}", env), raw = fmt::format("BM_RawMjStep/{}", env);
    if (has(e) && has(raw) && t.at(raw).items_per_second > 0) {
      rows.push_back({fmt::format("env / raw mj_step steps per second, {}", env),
                      fmt::format("{:.3f}", t.at(e).items_per_second / t.at(raw).items_per_second), "≥ 0.95"});
    }
  }
  for (const auto& p : peer) {
    std::string name, target;
    if (p.what == "ensemble_update") {
      name = fmt::format("BM_EnsembleUpdate/{}/{}", p.n, p.m);
      target = "≥ 2.5";
    } else if (p.what == "sac_update") {
      name = fmt::format("BM_SacUpdate/n:{}/m:{}", p.n, p.m);
      target = "≥ 1.5";
    } else {
      continue;
    }
    if (!has(name)) continue;
    rows.push_back({fmt::format("PyTorch-Python peer / CDM, {} n={} m={}", p.what, p.n, p.m),
                    fmt::format("{:.2f} ({:.2f} ms / {:.2f} ms)", p.ms / t.at(name).ms, p.ms, t.at(name).ms), target});
  }

  std::string md;
  md += fmt::format("CPU: {}; vector extensions: {}; vector path taken: {}.\n\n", context_value(ctx, "cpu_model"),
                    context_value(ctx, "cpu_extensions"), context_value(ctx, "vector_path"));
  md += fmt::format(
      "Machine: {} CPU(s) at {} MHz, load average {}; {}; allocator: {}; BLAS kernel: {}; layers' GEMM: {}.\n\n",
      context_value(ctx, "num_cpus"), context_value(ctx, "mhz_per_cpu"), context_value(ctx, "load_avg"),
      context_value(ctx, "date"), context_value(ctx, "allocator"), context_value(ctx, "blas_kernel"),
      context_value(ctx, "gemm"));
  md += "| ratio | measured | target |\n|---|---|---|\n";
  for (const auto& r : rows) md += fmt::format("| {} | {} | {} |\n", r.what, r.value, r.target);
  md += "\n| benchmark | time (ms) | items/s |\n|---|---|---|\n";
  for (const auto& [name, v] : t) {
    md += fmt::format("| {} | {:.4g} | {} |\n", name, v.ms,
                      v.items_per_second > 0 ? fmt::format("{:.4g}", v.items_per_second) : "");
  }
  return md;
}

}  // namespace cdm::experiments
