#include "experiments/evaluation_record.h"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdm/core/atomic_file.h"
#include "cdm/core/error.h"

namespace cdm::experiments {
namespace {

namespace fs = std::filesystem;

nlohmann::json to_json(const EvaluationRecord& r) {
  return {{"obs_noise", r.obs_noise}, {"model_noise", r.model_noise}, {"episodes", r.episodes},
          {"run_seed", r.run_seed},   {"seed", r.seed},               {"sets", r.sets},
          {"env_steps", r.env_steps}, {"mean", r.mean},               {"std", r.std},
          {"cost", r.cost},           {"returns", r.returns}};
}

EvaluationRecord from_json(const nlohmann::json& j) {
  EvaluationRecord r;
  r.obs_noise = j.at("obs_noise").get<double>();
  r.model_noise = j.at("model_noise").get<double>();
  r.episodes = j.at("episodes").get<int>();
  r.run_seed = j.at("run_seed").get<bool>();
  r.seed = j.at("seed").get<uint64_t>();
  r.sets = j.at("sets").get<std::vector<std::string>>();
  r.env_steps = j.at("env_steps").get<int64_t>();
  r.mean = j.at("mean").get<double>();
  r.std = j.at("std").get<double>();
  r.cost = j.at("cost").get<double>();
  r.returns = j.at("returns").get<std::vector<double>>();
  if (r.episodes < 1 || r.obs_noise < 0 || r.model_noise < 0) {
    throw InputError("an entry has fewer than one episode or a negative noise");
  }
  return r;
}

}  // namespace

bool EvaluationRecord::same_condition(const EvaluationRecord& o) const {
  return obs_noise == o.obs_noise && model_noise == o.model_noise && episodes == o.episodes &&
         run_seed == o.run_seed && (run_seed || seed == o.seed) && sets == o.sets;
}

std::string EvaluationRecord::condition() const {
  std::string s;
  if (obs_noise > 0) s += fmt::format("obs noise {}", obs_noise);
  if (model_noise > 0) s += fmt::format("{}model noise {}", s.empty() ? "" : ", ", model_noise);
  if (s.empty()) s = "no noise";
  s += fmt::format(", {} episodes", episodes);
  if (!run_seed) s += fmt::format(", seed {}", seed);
  for (const auto& k : sets) s += ", " + k;
  return s;
}

std::vector<EvaluationRecord> read_evaluations(const std::string& run_dir) {
  const auto path = fs::path(run_dir) / kEvaluationsFile;
  std::ifstream in(path);
  if (!in) return {};
  std::vector<EvaluationRecord> out;
  try {
    const auto j = nlohmann::json::parse(in);
    for (const auto& e : j.at("evaluations")) out.push_back(from_json(e));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("'{}' is not a valid evaluation record: {}", path.string(), e.what()));
  } catch (const InputError& e) {
    throw InputError(fmt::format("'{}' is not a valid evaluation record: {}", path.string(), e.what()));
  }
  return out;
}

void record_evaluation(const std::string& run_dir, const EvaluationRecord& record) {
  auto records = read_evaluations(run_dir);
  bool replaced = false;
  for (auto& r : records) {
    if (r.same_condition(record)) {
      r = record;
      replaced = true;
    }
  }
  if (!replaced) records.push_back(record);
  nlohmann::json j;
  j["evaluations"] = nlohmann::json::array();
  for (const auto& r : records) j["evaluations"].push_back(to_json(r));
  write_text_atomic((fs::path(run_dir) / kEvaluationsFile).string(), j.dump(2) + "\n");
}

}  // namespace cdm::experiments
