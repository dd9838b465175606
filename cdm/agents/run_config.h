#pragma once
// The configuration of a training run: what every run has (algorithm, steps, seed, device,
// environment, evaluation) and the algorithm's own settings sections, which sit at the top level
// beside them (`sac`, `model`, `schedule`, ...), so that keys read the same whatever the algorithm.
//
// Fields are documented once, in their visit() (`cdm config --markdown` prints them).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "envs/env.h"

namespace cdm::agents {

// The settings of one algorithm: a config section whose visit() lists the algorithm's own
// sections. Each algorithm derives its settings from AlgorithmSettingsOf<Itself>.
class AlgorithmSettings : public config::Section {
 public:
  virtual std::unique_ptr<AlgorithmSettings> clone() const = 0;
};

template <class Derived>
class AlgorithmSettingsOf : public AlgorithmSettings {
 public:
  std::unique_ptr<AlgorithmSettings> clone() const override {
    return std::make_unique<Derived>(static_cast<const Derived&>(*this));
  }
};

// How often and how long the training loop evaluates and checkpoints (config section `eval`).
struct EvalConfig : config::Section {
  int every = 1;
  int episodes = 10;
  int checkpoint_every = 1;
  int video_every = 0;
  void visit(config::Visitor& v) override;
};

// What a run writes beside metrics.csv (config section `log`).
struct LogConfig : config::Section {
  bool tensorboard = true;
  void visit(config::Visitor& v) override;
};

class RunConfig : public config::Section {
 public:
  std::string algo = "cdm";
  int64_t steps = 15000;
  int64_t seed = 0;
  std::string device = "auto";
  int threads = 1;
  envs::EnvOptions env;
  EvalConfig eval;
  LogConfig log;

  // A run of algorithm `algo` with its default settings; `known` lists the valid values of the
  // `algo` key (every registered algorithm).
  RunConfig(std::string algo, std::unique_ptr<AlgorithmSettings> settings, std::vector<std::string> known);
  RunConfig(const RunConfig& other);
  RunConfig& operator=(const RunConfig& other);
  RunConfig(RunConfig&&) noexcept = default;
  RunConfig& operator=(RunConfig&&) noexcept = default;

  // The algorithm's settings as their concrete type; throws cdm::Error if they are of another.
  template <class T>
  const T& settings() const {
    const auto* s = dynamic_cast<const T*>(settings_.get());
    if (!s) throw Error("RunConfig: the settings belong to another algorithm than '" + algo + "'");
    return *s;
  }
  template <class T>
  T& settings() {
    return const_cast<T&>(static_cast<const RunConfig&>(*this).settings<T>());
  }
  AlgorithmSettings& algorithm_settings() { return *settings_; }

  void visit(config::Visitor& v) override;
  // The keys every run has (visit() without the algorithm's sections).
  void visit_common(config::Visitor& v);
  void validate() const override;

 private:
  std::string settings_of_;  // the algorithm whose settings settings_ holds
  std::unique_ptr<AlgorithmSettings> settings_;
  std::vector<std::string> known_;
};

}  // namespace cdm::agents
