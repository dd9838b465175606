#include "experiments/run.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/device.h"
#include "cdm/core/error.h"
#include "cdm/core/logging.h"
#include "cdm/core/progress.h"
#include "cdm/core/random.h"
#include "cdm/core/version.h"
#include "experiments/algorithms.h"
#include "experiments/presets.h"
#include "experiments/runtime.h"
#include "experiments/version_info.h"

namespace fs = std::filesystem;

namespace cdm::experiments {

const char* const kCommonMetricsColumns = "iteration,env_steps,wall_s,eval_return,eval_return_std,train_return";

std::string metrics_header(const agents::Algorithm& algorithm, bool cost) {
  std::string h = kCommonMetricsColumns;
  if (cost) h += ",eval_cost";
  for (const auto& c : algorithm.stat_columns()) h += "," + c;
  return h;
}

namespace {

constexpr uint64_t kStreamEval = 1'000'000;

std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.6g}", x) : std::string(""); }

// What the kept rows of a metrics file say.
struct KeptMetrics {
  double wall_s = 0.0;                                          // wall time of the last kept row
  double best_return = -std::numeric_limits<double>::infinity();  // best evaluation return
};

// Keeps the header and the rows of iterations ≤ `iteration`; a malformed row is an InputError.
KeptMetrics truncate_metrics(const std::string& path, const std::string& header, int64_t iteration) {
  KeptMetrics kept;
  std::ifstream in(path);
  if (!in) return kept;
  std::vector<std::string> keep;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      if (line != header) {
        throw InputError(fmt::format("'{}' is not the metrics file of this run: its header is '{}', expected '{}'",
                                     path, line, header));
      }
      keep.push_back(line);
      first = false;
      continue;
    }
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string it, steps, w, ret;
    std::getline(ss, it, ',');
    std::getline(ss, steps, ',');
    std::getline(ss, w, ',');
    std::getline(ss, ret, ',');
    try {
      if (std::stoll(it) > iteration) continue;
      kept.wall_s = std::stod(w);
      if (!ret.empty()) kept.best_return = std::max(kept.best_return, std::stod(ret));
    } catch (const std::exception&) {
      throw InputError(fmt::format("'{}': malformed row '{}'", path, line));
    }
    keep.push_back(line);
  }
  in.close();
  std::string text;
  for (const auto& l : keep) text += l + '\n';
  write_text_atomic(path, text);
  return kept;
}

}  // namespace

uint64_t evaluation_seed(int64_t run_seed) { return derive_seed(static_cast<uint64_t>(run_seed), kStreamEval); }

std::string checkpoint_path(const std::string& dir) { return (fs::path(dir) / "checkpoints" / "latest.pt").string(); }

namespace {

// The top-level `algo` of a YAML file, or "" when it has none.
std::string algo_of_file(const std::string& path) {
  YAML::Node node;
  try {
    node = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(fmt::format("config file '{}' cannot be opened", path));
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("config file '{}': YAML syntax error: {}", path, e.what()));
  }
  if (node.IsMap() && node["algo"] && node["algo"].IsScalar()) return node["algo"].Scalar();
  return "";
}

}  // namespace

agents::RunConfig resolve_config(const ConfigRequest& r) {
  std::string algo = r.algo;
  if (algo.empty()) {
    for (const auto& s : r.sets)
      if (s.rfind("algo=", 0) == 0) algo = s.substr(5);
  }
  if (algo.empty() && !r.config_file.empty()) algo = algo_of_file(r.config_file);
  if (algo.empty()) algo = "cdm";
  auto cfg = make_run_config(algo);
  if (!r.env.empty()) cfg.env.name = r.env;
  apply_preset(cfg, r.preset, cfg.env.name);
  if (!r.config_file.empty()) config::load_file(cfg, r.config_file);
  for (const auto& s : r.sets) config::apply_override(cfg, s);
  if (!r.env.empty()) cfg.env.name = r.env;
  cfg.algo = algo;
  return cfg;
}

agents::RunConfig load_run_config(const std::string& dir) {
  const auto path = (fs::path(dir) / "config.yaml").string();
  if (!fs::exists(path)) throw InputError(fmt::format("'{}' is not a run directory: {} is missing", dir, path));
  const std::string algo = algo_of_file(path);
  auto c = make_run_config(algo.empty() ? std::string("cdm") : algo);
  config::load_file(c, path);
  config::validate_all(c);
  return c;
}

RunSummary train_run(agents::RunConfig config, const RunOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("no run directory given");
  const fs::path dir(o.out_dir);
  const std::string metrics_path = (dir / "metrics.csv").string();
  const std::string ckpt = checkpoint_path(o.out_dir);
  if (o.resume) {
    const int64_t steps = config.steps;
    config = load_run_config(o.out_dir);
    if (steps > 0) config.steps = steps;
    if (!fs::exists(ckpt)) throw InputError(fmt::format("cannot resume: no checkpoint at '{}'", ckpt));
  } else if (fs::exists(dir / "config.yaml") || fs::exists(ckpt)) {
    throw InputError(fmt::format("run directory '{}' already holds a run; use --resume or another --out", o.out_dir));
  }
  config::validate_all(config);
  // The algorithm is made before anything is written, so that a setting it refuses (e.g. CPO
  // without env.cost) leaves no run directory behind.
  const torch::Device device = parse_device(config.device);
  set_threads(config.threads);
  const auto algorithm = make_algorithm(config.algo, config, device);
  fs::create_directories(dir / "checkpoints");
  add_log_file((dir / "log.txt").string());
  write_text_atomic((dir / "config.yaml").string(), config::to_yaml(config));
  auto& agent = *algorithm;
  const std::string header = metrics_header(agent, config.env.cost);
  KeptMetrics kept;
  if (o.resume) {
    agents::load_checkpoint(agent, ckpt);
    kept = truncate_metrics(metrics_path, header, agent.iteration());
    spdlog::info("resumed {} at iteration {}, {} env steps", o.out_dir, agent.iteration(), agent.env_steps());
  }
  const double wall_offset = kept.wall_s;
  const bool new_metrics = !fs::exists(metrics_path);
  std::ofstream metrics(metrics_path, std::ios::app);
  if (!metrics) throw Error(fmt::format("cannot write '{}'", metrics_path));
  if (new_metrics) metrics << header << '\n' << std::flush;

  spdlog::info("training {} on {} for {} env steps (seed {}, device {}, {} thread(s)) into {}", config.algo,
               config.env.name, config.steps, config.seed, device.str(), config.threads, o.out_dir);
  spdlog::info("allocator: {}; BLAS kernel: {}", runtime_settings().allocator,
               runtime_settings().blas_kernel.empty() ? "not OpenBLAS" : runtime_settings().blas_kernel);
  Progress progress(config.steps, fmt::format("{} {}", config.algo, config.env.name), stderr,
                    o.progress ? 10.0 : 1e9);
  RunSummary summary;
  summary.best_return = kept.best_return;
  int evaluations = 0;
  bool evaluated_last = false;
  std::string status;
  while (agent.env_steps() < config.steps) {
    const auto s = agent.iterate();
    evaluated_last = false;
    const bool last = agent.env_steps() >= config.steps;
    if (s.iteration % config.eval.every == 0 || last) {
      const auto ev = agent.evaluate(config.eval.episodes,
                                     evaluation_seed(config.seed));
      agent.after_evaluation(ev);
      const double wall = wall_offset + progress.elapsed();
      std::string row = fmt::format("{},{},{:.3f},{},{},{}", s.iteration, s.env_steps, wall, num(ev.mean),
                                    num(ev.std), num(s.train_return));
      if (config.env.cost) row += "," + num(ev.cost);
      for (const auto& [name, value] : s.values) row += "," + num(value);
      metrics << row << '\n' << std::flush;
      summary.final_return = ev.mean;
      summary.final_return_std = ev.std;
      summary.final_cost = ev.cost;
      summary.best_return = std::max(summary.best_return, ev.mean);
      ++evaluations;
      evaluated_last = true;
      status = fmt::format("eval {:.1f} ± {:.1f}", ev.mean, ev.std);
      spdlog::debug("iteration {}: {} env steps, {}", s.iteration, s.env_steps, status);
      if (evaluations % config.eval.checkpoint_every == 0 || last) agents::save_checkpoint(agent, ckpt);
    }
    progress.update(agent.env_steps(), status);
  }
  if (!evaluated_last && agent.iteration() > 0) {
    // Resumed past the end: report the stored final evaluation.
    const auto ev = agent.evaluate(config.eval.episodes,
                                   evaluation_seed(config.seed));
    summary.final_return = ev.mean;
    summary.final_return_std = ev.std;
    summary.final_cost = ev.cost;
    summary.best_return = std::max(summary.best_return, ev.mean);
  }
  progress.finish(status);
  summary.env_steps = agent.env_steps();
  summary.iterations = agent.iteration();
  summary.wall_s = wall_offset + progress.elapsed();

  nlohmann::json j;
  j["env"] = config.env.name;
  j["algo"] = config.algo;
  j["seed"] = config.seed;
  j["final_eval_return"] = summary.final_return;
  j["final_eval_return_std"] = summary.final_return_std;
  j["best_eval_return"] = summary.best_return;
  if (config.env.cost) j["final_eval_cost"] = summary.final_cost;
  j["env_steps"] = summary.env_steps;
  j["iterations"] = summary.iterations;
  j["wall_s"] = summary.wall_s;
  j["device"] = device.str();
  j["threads"] = config.threads;
  j["runtime"] = {{"allocator", runtime_settings().allocator}, {"blas_kernel", runtime_settings().blas_kernel}};
  j["versions"] = {{"cdm", CDM_VERSION}, {"libtorch", torch_version()}, {"full", version_string()}};
  write_text_atomic((dir / "summary.json").string(), j.dump(2) + "\n");
  return summary;
}

}  // namespace cdm::experiments
