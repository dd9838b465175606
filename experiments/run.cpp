#include "experiments/run.h"

#include <csignal>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/device.h"
#include "cdm/core/error.h"
#include "cdm/core/file_lock.h"
#include "cdm/core/logging.h"
#include "cdm/core/progress.h"
#include "cdm/core/random.h"
#include "cdm/agents/evaluation.h"
#include "cdm/core/stop_signals.h"
#include "cdm/core/version.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/vector_path.h"
#include "experiments/algorithms.h"
#include "experiments/build_info.h"
#include "experiments/metrics_file.h"
#include "experiments/presets.h"
#include "experiments/runtime.h"
#include "envs/registry.h"
#include "experiments/tensorboard.h"
#include "experiments/video/recorder.h"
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

// Keeps the header and the rows of iterations ≤ `iteration` (keep_metrics_through) in place.
KeptMetrics truncate_metrics(const std::string& path, const std::string& header, int64_t iteration) {
  std::ifstream in(path);
  if (!in) return {};
  auto kept = keep_metrics_through(in, header, iteration, path);
  in.close();
  write_text_atomic(path, kept.text);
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

namespace {

// Text indented by four spaces: a code block in TensorBoard's Markdown rendering of a text summary.
std::string indented(const std::string& text) {
  std::string out;
  bool line_start = true;
  for (char c : text) {
    if (line_start && c != '\n') out += "    ";
    out += c;
    line_start = c == '\n';
  }
  return out;
}

// UTC time as ISO 8601, to the second.
std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// A text field of an earlier summary.json in the run directory ("" when absent): a resumed run keeps
// its `started` time and its `preset`.
std::string earlier_summary_field(const fs::path& summary_path, const char* field) {
  std::ifstream in(summary_path);
  if (!in) return "";
  try {
    const auto j = nlohmann::json::parse(in);
    if (j.contains(field) && j[field].is_string()) return j[field].get<std::string>();
  } catch (const nlohmann::json::exception&) {
  }
  return "";
}

}  // namespace

void request_stop(int signal) { StopSignals::request(signal); }

RunSummary train_run(agents::RunConfig config, const RunOptions& o) {
  if (o.out_dir.empty()) throw ConfigError("no run directory given");
  const fs::path dir(o.out_dir);
  const std::string metrics_path = (dir / "metrics.csv").string();
  const std::string ckpt = checkpoint_path(o.out_dir);
  const auto already = [&] {
    return InputError(fmt::format("run directory '{}' already holds a run; use --resume or another --out", o.out_dir));
  };
  if (o.resume) {
    const int64_t steps = config.steps;
    config = load_run_config(o.out_dir);
    if (steps > 0 && steps < config.steps) {
      throw ConfigError(fmt::format("--steps {} is below the {} steps of the run in '{}': --resume continues a run "
                                    "(or extends it with a larger --steps), it does not shorten it",
                                    steps, config.steps, o.out_dir));
    }
    if (steps > 0) config.steps = steps;
  } else if (fs::exists(ckpt)) {
    throw already();
  }
  config::validate_all(config);
  // The algorithm is made before anything is written, so that a setting it refuses (e.g. CPO
  // without env.cost) leaves no run directory behind.
  const torch::Device device = parse_device(config.device);
  set_threads(config.threads);
  const auto algorithm = make_algorithm(config.algo, config, device);
  fs::create_directories(dir / "checkpoints");
  std::unique_ptr<FileLock> lock;
  try {
    lock = std::make_unique<FileLock>((dir / "lock").string());
  } catch (const LockedError& e) {
    throw InputError(fmt::format("run directory '{}' is in use by process {} (another `cdm train` or `--resume` of "
                                 "it); wait for it to end or stop it",
                                 o.out_dir, e.holder()));
  }
  // Under the lock, what the directory holds decides: a checkpoint is a run to resume; without one
  // (a start that failed or was killed before its first checkpoint) the run starts afresh.
  const bool has_checkpoint = fs::exists(ckpt);
  if (!o.resume && has_checkpoint) throw already();
  const bool resume = o.resume && has_checkpoint;
  const fs::path summary_path = dir / "summary.json";
  const std::string started = resume ? earlier_summary_field(summary_path, "started") : "";
  const std::string earlier_preset = resume ? earlier_summary_field(summary_path, "preset") : "";
  if (!resume) {
    std::error_code ec;
    fs::remove(metrics_path, ec);
    fs::remove(summary_path, ec);
    fs::remove_all(dir / "tb", ec);  // event files of a start that never wrote a checkpoint
  }
  LogFile log((dir / "log.txt").string());
  if (o.resume && !resume) {
    spdlog::info("{} holds no checkpoint yet: starting the run afresh from its config", o.out_dir);
  }
  auto& agent = *algorithm;
  Progress progress(config.steps, fmt::format("{} {}", config.algo, config.env.name), stderr,
                    o.progress ? 10.0 : 1e9);
  RunSummary summary;
  double wall_offset = 0.0;
  const std::string preset = !o.preset.empty()       ? o.preset
                             : !earlier_preset.empty() ? earlier_preset
                                                       : default_preset(config.algo);
  SummaryFile summary_file{summary_path.string(), started.empty() ? utc_now() : started, preset};
  const auto write_summary = [&](const std::string& status, const std::string& error) {
    summary.env_steps = agent.env_steps();
    summary.iterations = agent.iteration();
    summary.wall_s = wall_offset + progress.elapsed();
    summary_file.write(config, device, summary, status, error);
  };
  bool loaded = !resume;  // the algorithm holds the run's state: a failure may be recorded in summary.json
  try {
    write_text_atomic((dir / "config.yaml").string(), config::to_yaml(config));
    const std::string header = metrics_header(agent, config.env.cost);
    KeptMetrics kept;
    if (resume) {
      agents::load_checkpoint(agent, ckpt);
      loaded = true;
      kept = truncate_metrics(metrics_path, header, agent.iteration());
      spdlog::info("resumed {} at iteration {}, {} env steps", o.out_dir, agent.iteration(), agent.env_steps());
    }
    wall_offset = kept.wall_s;
    summary.best_return = kept.best_return;
    // A file killed before its header reached the disk is empty: it starts afresh as a missing one.
    const bool new_metrics = !fs::exists(metrics_path) || fs::file_size(metrics_path) == 0;
    std::ofstream metrics(metrics_path, std::ios::app);
    if (!metrics) throw Error(fmt::format("cannot write '{}'", metrics_path));
    if (new_metrics) metrics << header << '\n' << std::flush;
    const auto columns = split_fields(header);
    std::unique_ptr<TensorBoardWriter> tensorboard;
    if (config.log.tensorboard) {
      tensorboard = std::make_unique<TensorBoardWriter>(dir / "tb");
      if (tensorboard->first()) tensorboard->text("config", indented(config::to_yaml(config)), 0);
    }
    // eval.video_every: the first episode of every K-th evaluation, filmed as `cdm render` films it.
    std::unique_ptr<video::Recorder> recorder;
    int64_t filmed_steps = 0;
    if (config.eval.video_every > 0) {
      video::RecorderOptions ro;
      ro.dir = (dir / "videos").string();
      ro.episodes = 1;
      ro.file_name = [&filmed_steps](int) { return fmt::format("rl-video-step-{}.mp4", filmed_steps); };
      ro.on_error = [](const std::string& m) { spdlog::warn("no more videos of this run: {}", m); };
      recorder = std::make_unique<video::Recorder>(std::move(ro));
      recorder->prepare(*envs::make_env(config.env));  // a machine that cannot render fails before training
    }

    spdlog::info("training {} on {} for {} env steps (seed {}, device {}, {} thread(s)) into {}", config.algo,
                 config.env.name, config.steps, config.seed, device.str(), config.threads, o.out_dir);
    spdlog::info("allocator: {}; BLAS kernel: {}; layers' GEMM: {}; CPU: {} ({}), vector path {}",
                 runtime_settings().allocator,
                 runtime_settings().blas_kernel.empty() ? "not OpenBLAS" : runtime_settings().blas_kernel,
                 nn::to_string(nn::gemm_backend()), nn::cpu_model(), nn::cpu_vector_extensions(),
                 nn::to_string(nn::vector_path()));
    StopSignals signals(true, kExitInterrupted, "\nerror: interrupted again; the last checkpoint is intact\n");
    int evaluations = 0;
    bool evaluated_last = false;
    std::string status;
      const auto stop = [&](const std::string& when) {
        write_summary("interrupted", "");
        const std::string what = signals.caught() == SIGTERM ? "SIGTERM" : "SIGINT";
        const std::string msg = fmt::format(
            "interrupted by {} {} ({} env steps); checkpoint written; continue with `cdm train --resume --out {}`",
            what, when, agent.env_steps(), o.out_dir);
        log.error(msg);
        throw InterruptedError(msg);
      };
      while (agent.env_steps() < config.steps) {
        const auto s = agent.iterate();
        if (!s.complete) {  // stopped part-way through its collection
          agents::save_checkpoint(agent, ckpt);
          stop(fmt::format("during iteration {}", s.iteration));
        }
        evaluated_last = false;
        bool saved = false;
        const bool last = agent.env_steps() >= config.steps;
        if (s.iteration % config.eval.every == 0 || last) {
          const bool film = recorder && s.iteration % (int64_t{config.eval.every} * config.eval.video_every) == 0;
          filmed_steps = s.env_steps;
          agents::EvalResult ev;
          {
            const agents::ScopedEvaluationObserver watch(film ? recorder.get() : nullptr);
            ev = agent.evaluate(config.eval.episodes, evaluation_seed(config.seed));
          }
          agent.after_evaluation(ev);
          const double wall = wall_offset + progress.elapsed();
          std::string row = fmt::format("{},{},{:.3f},{},{},{}", s.iteration, s.env_steps, wall, num(ev.mean),
                                        num(ev.std), num(s.train_return));
          if (config.env.cost) row += "," + num(ev.cost);
          for (const auto& [name, value] : s.values) row += "," + num(value);
          metrics << row << '\n' << std::flush;
          if (!metrics) throw Error(fmt::format("cannot write '{}'", metrics_path));
          if (tensorboard) {
            std::vector<double> values{static_cast<double>(s.iteration), static_cast<double>(s.env_steps), wall,
                                       ev.mean, ev.std, s.train_return};
            if (config.env.cost) values.push_back(ev.cost);
            for (const auto& [name, value] : s.values) values.push_back(value);
            tensorboard->scalars(columns, values, s.env_steps);
          }
          summary.final_return = ev.mean;
          summary.final_return_std = ev.std;
          summary.final_cost = ev.cost;
          summary.best_return = std::max(summary.best_return, ev.mean);
          ++evaluations;
          evaluated_last = true;
          if (o.on_evaluation) o.on_evaluation(s.iteration, s.env_steps);
          status = fmt::format("eval {:.1f} ± {:.1f}", ev.mean, ev.std);
          log.info(fmt::format("iteration {}: {} of {} env steps, {}, train return {}", s.iteration, s.env_steps,
                               config.steps, status, num(s.train_return)));
          if (evaluations % config.eval.checkpoint_every == 0 || last) {
            agents::save_checkpoint(agent, ckpt);
            saved = true;
            write_summary(last ? "finished" : "running", "");
          }
        }
        progress.update(agent.env_steps(), status);
        if (signals.caught() != 0 && !last) {
          if (!saved) agents::save_checkpoint(agent, ckpt);
          stop(fmt::format("after iteration {}", agent.iteration()));
        }
      }
      if (!evaluated_last && agent.iteration() > 0) {
        // Resumed past the end: report the stored final evaluation.
        const auto ev = agent.evaluate(config.eval.episodes, evaluation_seed(config.seed));
        summary.final_return = ev.mean;
        summary.final_return_std = ev.std;
        summary.final_cost = ev.cost;
        summary.best_return = std::max(summary.best_return, ev.mean);
      }
      progress.finish(status);
      write_summary("finished", "");
  } catch (const InterruptedError&) {
    throw;
  } catch (const std::exception& e) {
    log.error(fmt::format("error: {}", e.what()));
    if (loaded) {
      try {
        write_summary("failed", e.what());
      } catch (const std::exception&) {
        // The summary cannot be written either (a full disk): the error above is the one to report.
      }
    }
    throw;
  }
  log.info(fmt::format("final evaluation: {:.2f} ± {:.2f} (best {:.2f}) after {} env steps, {:.1f} s",
                       summary.final_return, summary.final_return_std, summary.best_return, summary.env_steps,
                       summary.wall_s));
  return summary;
}

void SummaryFile::write(const agents::RunConfig& config, const torch::Device& device, const RunSummary& summary,
                        const std::string& status, const std::string& error) const {
  nlohmann::json j;
  j["status"] = status;
  j["env"] = config.env.name;
  j["algo"] = config.algo;
  j["preset"] = preset;
  j["seed"] = config.seed;
  j["steps"] = config.steps;
  j["final_eval_return"] = summary.final_return;
  j["final_eval_return_std"] = summary.final_return_std;
  j["best_eval_return"] = summary.best_return;
  if (config.env.cost) j["final_eval_cost"] = summary.final_cost;
  j["env_steps"] = summary.env_steps;
  j["iterations"] = summary.iterations;
  j["wall_s"] = summary.wall_s;
  j["started"] = started;
  j["updated"] = utc_now();
  if (status != "running") j["ended"] = j["updated"];
  if (!error.empty()) j["error"] = error;
  j["device"] = device.str();
  j["threads"] = config.threads;
  j["runtime"] = {{"allocator", runtime_settings().allocator},
                  {"blas_kernel", runtime_settings().blas_kernel},
                  {"gemm", nn::to_string(nn::gemm_backend())},
                  {"cpu", nn::cpu_model()},
                  {"cpu_extensions", nn::cpu_vector_extensions()},
                  {"vector_path", nn::to_string(nn::vector_path())}};
  j["versions"] = {{"cdm", CDM_VERSION}, {"libtorch", torch_version()}, {"full", version_string()}};
  const auto build = build_info();
  j["build"] = {{"commit", build.commit}, {"modified", build.modified}, {"build_type", build.build_type}};
  write_text_atomic(path, j.dump(2) + "\n");
}

}  // namespace cdm::experiments
