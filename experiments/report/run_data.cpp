#include "experiments/report/run_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdm/core/error.h"
#include "experiments/run.h"

namespace fs = std::filesystem;

namespace cdm::experiments::report {
namespace {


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
