#include "experiments/certify.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/device.h"
#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "envs/registry.h"
#include "experiments/algorithms.h"
#include "experiments/run.h"

namespace cdm::experiments {
namespace {

namespace fs = std::filesystem;
using contraction::Proportion;

constexpr double kPairPerturbation = 1e-3;  // per physical-state dimension
constexpr int64_t kDecayStates = 1000;      // model trajectories of the linearised decay

// Environments stepped in lockstep by one batched policy.
struct Lockstep {
  std::vector<std::unique_ptr<envs::Env>> envs;
  std::vector<std::vector<double>> obs;
  std::vector<char> alive;      // neither terminated nor truncated yet
  std::vector<char> terminated;
  // obs[i] is a state the trajectory reached at the latest step (or its start): the step that ends
  // an episode, by termination or by its time limit, still yields a real next state.
  std::vector<char> current;
  int obs_dim = 0, act_dim = 0;

  void add(std::unique_ptr<envs::Env> env, std::vector<double> o) {
    obs_dim = env->spec().obs_dim;
    act_dim = env->spec().act_dim;
    envs.push_back(std::move(env));
    obs.push_back(std::move(o));
    alive.push_back(1);
    terminated.push_back(0);
    current.push_back(1);
  }
  // The observations [B, n] in double precision, and as the networks take them.
  torch::Tensor obs_double() const {
    auto t = torch::empty({static_cast<int64_t>(envs.size()), obs_dim}, torch::kDouble);
    auto a = t.accessor<double, 2>();
    for (size_t i = 0; i < envs.size(); ++i)
      for (int j = 0; j < obs_dim; ++j) a[static_cast<int64_t>(i)][j] = obs[i][static_cast<size_t>(j)];
    return t;
  }
  torch::Tensor obs_tensor() const { return obs_double().to(torch::kFloat); }
  // One step of every live environment with the policy's actions; returns the actions [B, m].
  torch::Tensor step(const contraction::Controller& policy) {
    torch::Tensor act;
    {
      torch::NoGradGuard no_grad;
      act = policy(obs_tensor()).to(torch::kDouble).contiguous();
    }
    auto a = act.accessor<double, 2>();
    std::vector<double> u(static_cast<size_t>(act_dim));
    for (size_t i = 0; i < envs.size(); ++i) {
      current[i] = alive[i];
      if (!alive[i]) continue;
      for (int j = 0; j < act_dim; ++j) u[static_cast<size_t>(j)] = a[static_cast<int64_t>(i)][j];
      const auto info = envs[i]->step_into(u.data(), obs[i].data());
      if (info.terminated) terminated[i] = 1;
      if (info.terminated || info.truncated) alive[i] = 0;
    }
    return act;
  }
  bool any_alive() const { return std::any_of(alive.begin(), alive.end(), [](char a) { return a != 0; }); }
};

std::unique_ptr<envs::Env> fresh_env(const envs::EnvOptions& options, uint64_t seed, std::vector<double>& obs) {
  auto env = envs::make_env(options);
  env->seed(seed);
  obs.assign(static_cast<size_t>(env->spec().obs_dim), 0.0);
  env->reset_into(obs.data());
  return env;
}

double norm(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

nlohmann::json proportion_json(const Proportion& p) {
  return {{"fraction", p.value}, {"ci95", {p.low, p.high}}, {"successes", p.successes}, {"samples", p.trials}};
}

nlohmann::json one_step_json(const contraction::OneStepCertificate& c) {
  return {{"random_direction", proportion_json(c.random_direction)},
          {"worst_of_sampled_directions", proportion_json(c.sampled_worst)},
          {"exact_worst_direction", proportion_json(c.exact_worst)},
          {"mean_energy_ratio", c.mean_ratio},
          {"median_worst_gain", c.median_worst_gain},
          {"metric_lambda_min", c.lambda_min},
          {"metric_lambda_max", c.lambda_max}};
}

std::string pct(const Proportion& p) {
  return fmt::format("{:.1f} % [{:.1f}, {:.1f}]", 100 * p.value, 100 * p.low, 100 * p.high);
}

}  // namespace

std::optional<GoalSet> goal_set(const std::string& env) {
  if (env == "pendulum") {
    return GoalSet{"upright: |theta| <= 0.2 rad and |theta_dot| <= 1 rad/s for the last 50 steps",
                   [](const double* o) { return o[0] >= std::cos(0.2) && std::abs(o[2]) <= 1.0; }, 50};
  }
  if (env == "cartpole_continuous") {
    return GoalSet{"balanced: |theta| <= 0.05 rad, |theta_dot| <= 0.5 rad/s, |x| <= 2.4 m for the last 50 steps",
                   [](const double* o) {
                     return std::abs(o[2]) <= 0.05 && std::abs(o[3]) <= 0.5 && std::abs(o[0]) <= 2.4;
                   },
                   50};
  }
  if (env == "reacher") {
    return GoalSet{"fingertip within 0.02 m of the target for the last 10 steps",
                   [](const double* o) { return std::sqrt(o[8] * o[8] + o[9] * o[9] + o[10] * o[10]) <= 0.02; },
                   10};
  }
  if (env == "walker2d") {
    return GoalSet{"healthy (never terminated) for the whole episode", [](const double*) { return true; }, 0};
  }
  return std::nullopt;
}

Certificate certify(agents::Algorithm& algorithm, const agents::RunConfig& config, const CertifyOptions& o) {
  if (o.samples < 1 || o.horizon < 1 || o.basin_starts < 1 || o.pairs < 1 || o.directions < 1) {
    throw ConfigError("certify: samples, horizon, basin starts, pairs and directions must be >= 1");
  }
  auto view = algorithm.closed_loop_view();
  if (!view.states.defined() || view.states.size(0) < 2) {
    throw InputError(fmt::format("certify: the {} run has fewer than two stored states", algorithm.name()));
  }
  Certificate c;
  c.algo = algorithm.name();
  c.env = config.env.name;
  c.metric = view.metric ? "learned" : "identity";
  c.has_model = static_cast<bool>(view.model);
  c.alpha = view.alpha;
  c.env_steps = algorithm.env_steps();
  c.options = o;
  torch::manual_seed(derive_seed(o.seed, 0xce71));
  const contraction::Tangents tangents{view.model_tangent, view.policy_tangent};
  const auto states = view.states.to(torch::kFloat);
  const int64_t n = states.size(1);

  // One-step condition: buffer states and a box around them.
  if (c.has_model) {
    const auto idx = torch::randint(states.size(0), {o.samples}, torch::kLong);
    const auto buffer = states.index_select(0, idx);
    const auto lo = std::get<0>(states.min(0)), hi = std::get<0>(states.max(0));
    const auto range = hi - lo;
    const auto box = (lo - 0.1 * range) + torch::rand({o.samples, n}) * (1.2 * range);
    contraction::OneStepOptions so;
    so.alpha = view.alpha;
    so.directions = o.directions;
    c.one_step_buffer = contraction::one_step_certificate(view.metric, view.model, view.policy, tangents, buffer, so);
    c.one_step_box = contraction::one_step_certificate(view.metric, view.model, view.policy, tangents, box, so);
    c.lambda_min = c.one_step_buffer->lambda_min;
    c.lambda_max = c.one_step_buffer->lambda_max;
    c.model_decay = contraction::model_energy_decay(view.metric, view.model, view.policy, tangents,
                                                    buffer.slice(0, 0, std::min(o.samples, kDecayStates)), o.horizon);
  } else {
    const auto eig = torch::linalg_eigvalsh(contraction::metric_at(view.metric, states));
    c.lambda_min = eig.min().item<double>();
    c.lambda_max = eig.max().item<double>();
  }

  // Pairs of nearby true-environment trajectories.
  Lockstep a, b;
  Rng rng(derive_seed(o.seed, 0x9a1));
  for (int i = 0; i < o.pairs; ++i) {
    const uint64_t s = derive_seed(o.seed, 1000 + static_cast<uint64_t>(i));
    std::vector<double> oa, ob;
    auto ea = fresh_env(config.env, s, oa);
    auto eb = fresh_env(config.env, s, ob);
    auto state = ea->state();
    for (double& v : state) v += kPairPerturbation * rng.normal();
    eb->set_state(state);
    eb->observe(ob.data());
    a.add(std::move(ea), oa);
    b.add(std::move(eb), ob);
  }
  const auto starts = a.obs_tensor();
  std::vector<std::vector<double>> ratios(static_cast<size_t>(o.horizon) + 1);
  std::vector<double> e0(static_cast<size_t>(o.pairs)), d0(static_cast<size_t>(o.pairs));
  std::vector<double> model_errors;
  std::vector<torch::Tensor> true_obs{starts};
  std::vector<torch::Tensor> true_alive{torch::ones({o.pairs}, torch::kBool)};
  c.true_decay.mean_ratio.assign(static_cast<size_t>(o.horizon) + 1, std::nan(""));
  c.true_decay.count.assign(static_cast<size_t>(o.horizon) + 1, 0);
  for (int t = 0; t <= o.horizon; ++t) {
    // Energies of the pairs' differences at the first trajectory's states.
    const auto xa = a.obs_tensor(), xb = b.obs_tensor();
    const auto delta = (xb - xa).to(torch::kDouble);
    const auto M = contraction::metric_at(view.metric, xa);
    const auto e = (torch::matmul(M, delta.unsqueeze(-1)).squeeze(-1) * delta).sum(-1).contiguous();
    const auto energy = e.accessor<double, 1>();
    double sum = 0.0;
    int64_t count = 0;
    for (int i = 0; i < o.pairs; ++i) {
      const auto k = static_cast<size_t>(i);
      if (!(a.current[k] && b.current[k])) continue;
      const double d = norm(a.obs[k], b.obs[k]);
      if (t == 0) {
        e0[k] = energy[i];
        d0[k] = d;
      }
      if (d0[k] <= 0 || e0[k] <= 0) continue;
      ratios[static_cast<size_t>(t)].push_back(d / d0[k]);
      sum += energy[i] / e0[k];
      ++count;
    }
    c.true_decay.count[static_cast<size_t>(t)] = count;
    if (count > 0) c.true_decay.mean_ratio[static_cast<size_t>(t)] = sum / static_cast<double>(count);
    if (t == o.horizon) break;
    std::vector<char> live = a.alive;
    const auto act = a.step(view.policy);
    b.step(view.policy);
    if (c.has_model) {
      // Held-out real transitions: the model's one-step error on them.
      torch::NoGradGuard no_grad;
      const auto pred = view.model(xa, act.to(torch::kFloat))[0].to(torch::kDouble);
      const auto err = (pred - a.obs_double()).square().sum(-1).sqrt().contiguous();
      const auto error = err.accessor<double, 1>();
      for (int i = 0; i < o.pairs; ++i) {
        if (live[static_cast<size_t>(i)]) model_errors.push_back(error[i]);
      }
    }
    true_obs.push_back(a.obs_tensor());
    auto alive = torch::empty({o.pairs}, torch::kBool);
    for (int i = 0; i < o.pairs; ++i) alive[i] = a.current[static_cast<size_t>(i)] != 0;
    true_alive.push_back(alive);
  }
  c.true_fit = contraction::fit_exponential_bound(ratios);

  // Theorem 2: the model error, the bound and the tracking error.
  if (c.has_model && !model_errors.empty()) {
    std::sort(model_errors.begin(), model_errors.end());
    double sum = 0.0;
    for (double e : model_errors) sum += e;
    c.held_out = static_cast<int64_t>(model_errors.size());
    c.model_error_mean = sum / static_cast<double>(model_errors.size());
    c.model_error_p95 = model_errors[static_cast<size_t>(0.95 * static_cast<double>(model_errors.size() - 1))];
    c.model_error_max = model_errors.back();
    const double k = c.lambda_max / c.lambda_min / ((1 - c.alpha) * (1 - c.alpha));
    c.bound_max = c.model_error_max * c.model_error_max * k;
    c.bound_mean = c.model_error_mean * c.model_error_mean * k;
    torch::NoGradGuard no_grad;
    auto x = starts;
    for (size_t t = 1; t < true_obs.size(); ++t) {
      x = view.model(x, view.policy(x))[0];
      const auto err = (x - true_obs[t]).to(torch::kDouble).square().sum(-1);
      const auto live = true_alive[t] & torch::isfinite(err);
      const auto kept = live.sum().item<int64_t>();
      if (kept == 0) break;
      const double mean = torch::where(live, err, torch::zeros_like(err)).sum().item<double>() / static_cast<double>(kept);
      c.tracking_error_max = std::max(c.tracking_error_max, mean);
      c.tracking_error_final = mean;
    }
  }

  // Basin of attraction.
  c.goal = goal_set(config.env.name);
  if (c.goal) {
    for (const double scale : {1.0, 2.0}) {
      auto options = config.env;
      options.reset_noise *= scale;
      int64_t reached = 0;
      constexpr int kChunk = 250;
      for (int start = 0; start < o.basin_starts; start += kChunk) {
        Lockstep l;
        const int count = std::min(kChunk, o.basin_starts - start);
        for (int i = 0; i < count; ++i) {
          std::vector<double> obs;
          const uint64_t s = derive_seed(o.seed, 1'000'000 * static_cast<uint64_t>(scale) + start + i);
          auto env = fresh_env(options, s, obs);
          l.add(std::move(env), std::move(obs));
        }
        std::vector<int> inside(static_cast<size_t>(count), 0);  // consecutive steps in the goal set
        while (l.any_alive()) {
          l.step(view.policy);
          for (int i = 0; i < count; ++i) {
            const auto k = static_cast<size_t>(i);
            inside[k] = c.goal->contains(l.obs[k].data()) ? inside[k] + 1 : 0;
          }
        }
        for (int i = 0; i < count; ++i) {
          const auto k = static_cast<size_t>(i);
          if (!l.terminated[k] && inside[k] >= c.goal->hold) ++reached;
        }
      }
      c.basin.emplace_back(scale, contraction::wilson_interval(reached, o.basin_starts));
    }
  }
  return c;
}

nlohmann::json Certificate::to_json() const {
  nlohmann::json j;
  j["algo"] = algo;
  j["env"] = env;
  j["env_steps"] = env_steps;
  j["metric"] = metric;
  j["model"] = has_model;
  j["alpha"] = alpha;
  j["options"] = {{"samples", options.samples}, {"horizon", options.horizon},
                  {"basin_starts", options.basin_starts}, {"pairs", options.pairs},
                  {"directions", options.directions}, {"seed", options.seed}};
  if (one_step_buffer) j["one_step"]["replay_buffer"] = one_step_json(*one_step_buffer);
  if (one_step_box) j["one_step"]["box"] = one_step_json(*one_step_box);
  std::vector<double> reference;
  for (int t = 0; t <= options.horizon; ++t) reference.push_back(std::pow(alpha, 2.0 * t));
  j["decay"]["alpha_2t"] = reference;
  if (!model_decay.empty()) j["decay"]["model_mean_energy_ratio"] = model_decay;
  j["decay"]["true_env_mean_energy_ratio"] = true_decay.mean_ratio;
  j["decay"]["true_env_pairs_present"] = true_decay.count;
  j["decay"]["true_env_fit"] = {{"C", true_fit.C}, {"lambda", true_fit.lambda}, {"points", true_fit.points},
                                {"perturbation", kPairPerturbation}};
  if (goal) {
    j["basin"]["goal"] = goal->description;
    for (const auto& [scale, p] : basin) j["basin"][fmt::format("reset_width_x{}", scale)] = proportion_json(p);
  } else {
    j["basin"] = nullptr;
  }
  j["theorem2"] = {{"m", lambda_min}, {"M_bar", lambda_max}};
  if (has_model) {
    j["theorem2"]["model_error"] = {{"mean", model_error_mean}, {"p95", model_error_p95},
                                    {"max", model_error_max}, {"held_out_transitions", held_out}};
    j["theorem2"]["bound_with_max_error"] = bound_max;
    j["theorem2"]["bound_with_mean_error"] = bound_mean;
    j["theorem2"]["tracking_error_sq_max_over_t"] = tracking_error_max;
    j["theorem2"]["tracking_error_sq_at_T"] = tracking_error_final;
  }
  return j;
}

std::string Certificate::table() const {
  std::string s = fmt::format("{} on {} ({} env steps), metric: {}, alpha = {}\n", algo, env, env_steps, metric, alpha);
  auto row = [&s](const std::string& name, const std::string& value) { s += fmt::format("  {:<44} {}\n", name, value); };
  if (one_step_buffer) {
    row("one-step, buffer, random direction", pct(one_step_buffer->random_direction));
    row(fmt::format("one-step, buffer, worst of {}", options.directions), pct(one_step_buffer->sampled_worst));
    row("one-step, buffer, exact worst direction", pct(one_step_buffer->exact_worst));
    row("one-step, box, random direction", pct(one_step_box->random_direction));
    row("one-step, box, exact worst direction", pct(one_step_box->exact_worst));
  } else {
    row("one-step condition", "no model");
  }
  const auto T = static_cast<size_t>(options.horizon);
  if (!model_decay.empty()) {
    row(fmt::format("model E_T/E_0 (T = {})", T), fmt::format("{:.3g} (alpha^2T = {:.3g})", model_decay[T],
                                                               std::pow(alpha, 2.0 * static_cast<double>(T))));
  }
  row(fmt::format("true env E_T/E_0 (T = {}, {} pairs)", T, true_decay.count[T]),
      fmt::format("{:.3g}", true_decay.mean_ratio[T]));
  row("true env fit |dx_t| <= C exp(-lambda t) |dx_0|", fmt::format("C = {:.3g}, lambda = {:.3g}", true_fit.C, true_fit.lambda));
  if (goal) {
    for (const auto& [scale, p] : basin) row(fmt::format("basin, reset width x{}", scale), pct(p));
  } else {
    row("basin", "no goal set for this environment");
  }
  row("metric spectrum m, M_bar", fmt::format("{:.3g}, {:.3g}", lambda_min, lambda_max));
  if (has_model) {
    row("model error eps (mean, max)", fmt::format("{:.3g}, {:.3g} ({} held-out)", model_error_mean, model_error_max, held_out));
    row("theorem 2 bound (max eps)", fmt::format("{:.3g}", bound_max));
    row("tracking error^2 (max over t, at T)", fmt::format("{:.3g}, {:.3g}", tracking_error_max, tracking_error_final));
  }
  return s;
}

Certificate certify_run(const std::string& run_dir, const CertifyOptions& options, const std::string& device) {
  auto cfg = load_run_config(run_dir);
  if (!device.empty()) cfg.device = device;
  set_threads(cfg.threads);
  const auto agent = make_algorithm(cfg.algo, cfg, parse_device(cfg.device));
  agents::load_checkpoint(*agent, checkpoint_path(run_dir));
  auto c = certify(*agent, cfg, options);
  write_text_atomic((fs::path(run_dir) / "certificate.json").string(), c.to_json().dump(2) + "\n");
  return c;
}

}  // namespace cdm::experiments
