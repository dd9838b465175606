#include "experiments/report/run_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdm/core/error.h"
#include "experiments/evaluation_record.h"
#include "experiments/run.h"

namespace fs = std::filesystem;

namespace cdm::experiments::report {
namespace {

using Scale = Measurement::Scale;

// A finite number at `path` of `j` (nullopt: absent, null — NaN is written as null — or not finite).
std::optional<double> number_at(const nlohmann::json& j, const nlohmann::json::json_pointer& path) {
  if (!j.contains(path)) return std::nullopt;
  const auto& v = j.at(path);
  if (!v.is_number()) return std::nullopt;
  const double x = v.get<double>();
  return std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
}

// The last finite entry of the array at `path`, if it is the array's last entry.
std::optional<double> last_of(const nlohmann::json& j, const nlohmann::json::json_pointer& path) {
  if (!j.contains(path) || !j.at(path).is_array() || j.at(path).empty()) return std::nullopt;
  const auto& v = j.at(path).back();
  if (!v.is_number() || !std::isfinite(v.get<double>())) return std::nullopt;
  return v.get<double>();
}

// The headline values of a parsed certificate.json (see read_certificate).
void read_certificate_values(const nlohmann::json& j, RunData& r) {
  if (!j.is_object()) throw InputError("not a JSON object");
  if (j.value("env_steps", int64_t{-1}) != r.env_steps) {
    ++r.stale_measurements;
    return;
  }
  using P = nlohmann::json::json_pointer;
  const auto add = [&](const std::string& name, std::optional<double> v, Scale scale) {
    if (v) r.measurements.push_back({name, *v, scale});
  };
  add("one-step, buffer, random direction", number_at(j, P("/one_step/replay_buffer/random_direction/fraction")),
      Scale::kFraction);
  add("one-step, buffer, exact worst direction",
      number_at(j, P("/one_step/replay_buffer/exact_worst_direction/fraction")), Scale::kFraction);
  add("one-step, box, exact worst direction", number_at(j, P("/one_step/box/exact_worst_direction/fraction")),
      Scale::kFraction);
  const auto T = j.contains(P("/options/horizon")) ? j.at(P("/options/horizon")).get<int64_t>() : int64_t{0};
  add(fmt::format("model E_{}/E_0", T), last_of(j, P("/decay/model_mean_energy_ratio")), Scale::kRatio);
  add(fmt::format("true env E_{}/E_0", T), last_of(j, P("/decay/true_env_mean_energy_ratio")), Scale::kRatio);
  add("true env fitted rate lambda", number_at(j, P("/decay/true_env_fit/lambda")), Scale::kPlain);
  add("basin, reset width x1", number_at(j, P("/basin/reset_width_x1/fraction")), Scale::kFraction);
  add("basin, reset width x2", number_at(j, P("/basin/reset_width_x2/fraction")), Scale::kFraction);
}

// certificate.json's headline values (experiments/certify.h), when it certifies the checkpoint at
// `env_steps`.
void read_certificate(const fs::path& dir, RunData& r) {
  const auto path = dir / "certificate.json";
  std::ifstream in(path);
  if (!in) return;
  try {
    read_certificate_values(nlohmann::json::parse(in), r);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("'{}' is not a certificate of `cdm certify`: {}", path.string(), e.what()));
  } catch (const InputError& e) {
    throw InputError(fmt::format("'{}' is not a certificate of `cdm certify`: {}", path.string(), e.what()));
  }
}

// evaluations.json's returns of the checkpoint at `env_steps`, and for each noisy condition with a
// clean one of the same episodes, seed and overrides, the change the noise makes.
void read_recorded_evaluations(const fs::path& dir, RunData& r) {
  std::vector<EvaluationRecord> current;
  for (auto& e : read_evaluations(dir.string())) {
    if (e.env_steps == r.env_steps) {
      current.push_back(std::move(e));
    } else {
      ++r.stale_measurements;
    }
  }
  for (const auto& e : current) r.measurements.push_back({"return, " + e.condition(), e.mean, Scale::kPlain});
  for (const auto& e : current) {
    if (!e.noisy()) continue;
    auto clean = e;
    clean.obs_noise = clean.model_noise = 0.0;
    for (const auto& c : current) {
      if (c.same_condition(clean)) {
        r.measurements.push_back({"return change, " + e.condition(), e.mean - c.mean, Scale::kPlain});
        break;
      }
    }
  }
}


void find_runs(const fs::path& dir, int depth, std::vector<std::string>& out) {
  if (fs::exists(dir / "config.yaml")) {
    out.push_back(dir.lexically_normal().string());
    return;
  }
  if (depth == 0) return;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory(ec)) find_runs(e.path(), depth - 1, out);
  }
}

}  // namespace

RunData read_run(const std::string& dir) {
  RunData r;
  r.dir = dir;
  try {
    r.config = load_run_config(dir);
  } catch (const Error& e) {
    throw InputError(fmt::format("run directory '{}': {}", dir, e.what()));
  }
  const fs::path d(dir);
  r.status = "running";
  r.final_return = kNaN;
  bool final_from_summary = false;
  if (std::ifstream in(d / "summary.json"); in) {
    try {
      const auto j = nlohmann::json::parse(in);
      r.status = j.value("status", "running");
      r.preset = j.value("preset", "");
      r.wall_s = j.value("wall_s", 0.0);
      if (j.contains("build") && j["build"].is_object()) {
        const auto& b = j["build"];
        r.commit = b.value("commit", "");
        if (!r.commit.empty() && b.value("modified", false)) r.commit += " (modified)";
        r.build_type = b.value("build_type", "");
      }
      if (j.contains("runtime") && j["runtime"].is_object()) {
        const auto& rt = j["runtime"];
        r.blas_kernel = rt.value("blas_kernel", "");
        r.gemm = rt.value("gemm", "");
        r.cpu = rt.value("cpu", "");
        r.vector_path = rt.value("vector_path", "");
      }
      if (r.status == "finished" && j.contains("final_eval_return") && j["final_eval_return"].is_number()) {
        r.final_return = j["final_eval_return"].get<double>();
        final_from_summary = true;
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(fmt::format("'{}' is not valid JSON: {}", (d / "summary.json").string(), e.what()));
    }
  }
  const auto metrics_path = d / "metrics.csv";
  // An empty file is a run whose header is not written yet (it has no rows).
  std::error_code ec;
  if (fs::exists(metrics_path) && fs::file_size(metrics_path, ec) > 0 && !ec) {
    r.metrics = read_metrics_file(metrics_path.string());
  }
  const auto returns = r.metrics.column("eval_return");
  r.best_return = kNaN;
  for (double x : returns) {
    if (std::isfinite(x)) r.best_return = std::isfinite(r.best_return) ? std::max(r.best_return, x) : x;
  }
  if (!r.metrics.rows.empty()) {
    const auto steps = r.metrics.column("env_steps");
    if (!steps.empty() && std::isfinite(steps.back())) r.env_steps = static_cast<int64_t>(steps.back());
    if (!final_from_summary && !returns.empty()) r.final_return = returns.back();
    const auto wall = r.metrics.column("wall_s");
    if (r.wall_s <= 0.0 && !wall.empty() && std::isfinite(wall.back())) r.wall_s = wall.back();
  }
  read_certificate(d, r);
  read_recorded_evaluations(d, r);
  return r;
}

std::vector<std::string> find_run_dirs(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  for (const auto& p : paths) {
    if (!fs::exists(p)) throw InputError(fmt::format("'{}' does not exist", p));
    if (!fs::is_directory(p)) throw InputError(fmt::format("'{}' is not a directory (a run or a sweep)", p));
    const size_t before = out.size();
    find_runs(fs::path(p), 4, out);
    if (out.size() == before) {
      throw InputError(fmt::format("'{}' holds no run directory (none with a config.yaml within four levels)", p));
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace cdm::experiments::report
