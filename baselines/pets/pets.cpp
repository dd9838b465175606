#include "baselines/pets/pets.h"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::baselines {
namespace {

// LibTorch's CPU generator seeded for a scope and restored after it, so that an evaluation draws
// the same samples for the same seed and leaves the training stream as it was.
class SeededTorchGenerator {
 public:
  explicit SeededTorchGenerator(uint64_t seed) : saved_(at::detail::getDefaultCPUGenerator().get_state()) {
    at::manual_seed(seed);
  }
  ~SeededTorchGenerator() {
    auto generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(saved_);
  }
  SeededTorchGenerator(const SeededTorchGenerator&) = delete;
  SeededTorchGenerator& operator=(const SeededTorchGenerator&) = delete;

 private:
  torch::Tensor saved_;
};

agents::OffPolicySchedule runner_schedule(const PetsSchedule& s) {
  agents::OffPolicySchedule r;
  r.warmup_steps = s.warmup_steps;
  r.iteration_steps = s.train_every;
  r.updates_per_step = 0;
  r.policy_updates = 0;
  r.replay_capacity = s.replay_capacity;
  return r;
}

}  // namespace

void PetsSchedule::visit(config::Visitor& v) {
  v.field("warmup_steps", warmup_steps, "env steps with uniformly random actions before planning starts",
          config::at_least(0));
  v.field("train_every", train_every, "env steps per iteration; the model is refitted at the start of each",
          config::at_least(1));
  v.field("replay_capacity", replay_capacity, "real transitions kept", config::closed(1, 100000000));
}

PetsSettings::PetsSettings() {
  // mbrl-lib's PETS on cartpole: lr 7.5e-4, weight decay 3e-5, no hold-out (elites by training MSE),
  // 25 epochs per fit with patience 25.
  model_train.lr = 7.5e-4;
  model_train.weight_decay = 3e-5;
  model_train.holdout_ratio = 0.0;
  model_train.max_epochs = 25;
  model_train.patience = 25;
}

void PetsSettings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "data collection and model refits");
  v.section("planner", planner, "CEM planner over action sequences");
  v.section("model", model, "probabilistic dynamics ensemble (the reward is the environment's)");
  v.section("model_train", model_train, "training of the ensemble");
}

void PetsSettings::validate() const {
  models::validate_ensemble_config(model, "model");
  if (planner.elites() < 2) {
    throw ConfigError(fmt::format("config keys 'planner.population' ({}) and 'planner.elite_ratio' ({}) give {} "
                                  "CEM elite; at least 2 are needed to estimate a variance",
                                  planner.population, planner.elite_ratio, planner.elites()));
  }
}

Pets::Pets(const agents::RunConfig& config, torch::Device device)
    : settings_(config.settings<PetsSettings>()),
      device_(device),
      runner_(config, runner_schedule(settings_.schedule)),
      planner_(settings_.planner, runner_.spec().act_low, runner_.spec().act_high, device),
      eval_planner_(planner_),
      mode_(models::Propagator::mode_of(settings_.model.propagation)) {
  const auto& spec = runner_.spec();
  model_ = models::ProbabilisticEnsemble(spec.obs_dim, spec.act_dim, /*learn_reward=*/false, settings_.model);
  model_->to(device_);
  model_->eval();
  trainer_ = std::make_unique<models::ProbabilisticTrainer>(model_, settings_.model_train);
}

std::vector<std::string> Pets::stat_columns() const {
  return {"model_loss", "model_val_mse", "model_epochs", "plan_ms", "plan_value", "model_transitions_per_s"};
}

torch::Tensor Pets::sequence_values(const torch::Tensor& obs, const torch::Tensor& sequences) {
  torch::NoGradGuard no_grad;
  const int64_t P = sequences.size(0), H = sequences.size(1), np = settings_.planner.particles;
  const auto& env = runner_.env();
  models::Propagator propagate(model_, mode_, P * np);
  auto state = obs.unsqueeze(0).expand({P * np, -1}).contiguous();
  // Row r is particle r % np of candidate r / np.
  const auto actions = sequences.repeat_interleave(np, 0);  // [P·np, H, m]
  auto total = torch::zeros({P * np}, state.options());
  auto done = torch::zeros({P * np}, state.options().dtype(torch::kBool));
  for (int64_t t = 0; t < H; ++t) {
    const auto act = actions.select(1, t);
    const auto next = propagate.step(state, act).next_obs;
    const auto r = env.reward(state, act, next).to(total.dtype());
    total += torch::where(done, torch::zeros_like(r), r);
    done = done.logical_or(env.terminated(next));
    state = next;
  }
  model_transitions_ += P * np * H;
  const auto values = total.view({P, np}).mean(1);
  runner_.check_finite("the model's predicted return", values.sum().item<double>());
  return values;
}

void Pets::plan(CemPlanner& planner, const double* obs, double* action, bool new_episode) {
  if (new_episode) planner.reset();
  const int64_t n = runner_.spec().obs_dim, m = runner_.spec().act_dim;
  const auto x = torch::from_blob(const_cast<double*>(obs), {n}, torch::kDouble).to(torch::kFloat).to(device_);
  const auto a = planner.plan([&](const torch::Tensor& seq) { return sequence_values(x, seq); })
                     .to(torch::kCPU, torch::kDouble)
                     .contiguous();
  std::copy(a.data_ptr<double>(), a.data_ptr<double>() + m, action);
}

agents::IterationStats Pets::iterate() {
  const double nan = std::nan("");
  // The model fit's results, the planned actions, the model transitions before the iteration and
  // the planning time: fresh, or where a stop part-way through the collection left them (the fit
  // is done).
  const bool continued = runner_.in_iteration();
  auto sums = continued ? runner_.kept_sums(6)
                        : std::vector<double>{nan, nan, nan, 0.0, static_cast<double>(model_transitions_), 0.0};
  double &model_loss = sums[0], &val_mse = sums[1], &epochs = sums[2], &planned = sums[3],
         &transitions_before = sums[4], &seconds = sums[5];
  const auto& replay = runner_.replay();
  if (!continued && runner_.env_steps() >= settings_.schedule.warmup_steps && replay.size() >= 2) {
    const auto fit = trainer_->fit(replay.stored(), runner_.rng());
    model_loss = fit.train_loss;
    val_mse = fit.elite_val_mse();
    epochs = fit.epochs;
    runner_.check_finite("model_loss", model_loss);
    runner_.check_parameters("model", *model_);
    ++model_trainings_;
  }
  const auto start = std::chrono::steady_clock::now();
  auto& env = runner_.env();
  const bool collected = runner_.collect_iteration(
      [&](const double* obs, double* action) {
        plan(planner_, obs, action, env.elapsed_steps() == 0);
        ++planned;
      },
      runner_.total_steps(), {});
  seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!collected) return runner_.stop_iteration(sums);

  agents::IterationStats out;
  out.iteration = runner_.iteration() + 1;
  out.train_return = runner_.take_train_return();
  out.values = {{"model_loss", model_loss},
                {"model_val_mse", val_mse},
                {"model_epochs", epochs},
                {"plan_ms", planned > 0 ? 1000.0 * seconds / planned : nan},
                {"plan_value", planned > 0 ? planner_.last_best_value() : nan},
                {"model_transitions_per_s",
                 planned > 0 ? (static_cast<double>(model_transitions_) - transitions_before) / seconds : nan}};
  runner_.finish_iteration();
  out.env_steps = runner_.env_steps();
  return out;
}

agents::EvalResult Pets::evaluate(int episodes, uint64_t seed) {
  const SeededTorchGenerator scope(seed);
  bool new_episode = true;
  return runner_.evaluate(
      [&](const double* obs, double* action) {
        plan(eval_planner_, obs, action, new_episode);
        new_episode = false;
      },
      episodes, seed, [&] { new_episode = true; });
}

std::string Pets::fingerprint() const {
  const auto& spec = runner_.spec();
  const auto& c = settings_;
  return fmt::format("algo=pets env={} obs={} act={} model={}x{}x{} elites={}", spec.name, spec.obs_dim,
                     spec.act_dim, c.model.members, c.model.hidden, c.model.layers, c.model.elites);
}

void Pets::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, model, model_opt;
  runner_.save(runner);
  model_->save(model);
  trainer_->optimizer().save(model_opt);
  archive.write("runner", runner);
  archive.write("model", model);
  archive.write("model_optim", model_opt);
  archive.write("counters", torch::tensor({model_trainings_, model_transitions_}));
  archive.write("planner_warm_start", planner_.warm_start().cpu());
}

void Pets::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, model, model_opt;
  torch::Tensor counters;
  archive.read("runner", runner);
  archive.read("model", model);
  archive.read("model_optim", model_opt);
  archive.read("counters", counters);
  if (counters.numel() != 2) throw Error("checkpoint: malformed PETS counters");
  auto optim = trainer_->optimizer().read(model_opt, "model_optim");
  runner_.load(runner);
  model_->load(model);
  trainer_->optimizer().commit(std::move(optim));
  model_->eval();
  model_trainings_ = counters[0].item<int64_t>();
  model_transitions_ = counters[1].item<int64_t>();
  torch::Tensor warm_start;
  if (archive.try_read("planner_warm_start", warm_start)) {
    planner_.set_warm_start(warm_start);
  } else {
    planner_.reset();  // a checkpoint from before the episode in progress was kept
  }
}

}  // namespace cdm::baselines
