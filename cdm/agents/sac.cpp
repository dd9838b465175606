#include "cdm/agents/sac.h"

#include <algorithm>
#include <cmath>
#include <string>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/nn/mlp.h"

namespace cdm::agents {

namespace detail {

namespace {

// One Adam step on n floats: m ← β₁m + (1−β₁)g, v ← β₂v + (1−β₂)g², p ← p − s·m / (√v·c + ε)
// with s = lr / (1 − β₁ᵗ) and c = 1 / √(1 − β₂ᵗ).
struct AdamCoefficients {
  float beta1, beta2, step_size, inv_sqrt_bc2, eps;
};

void adam_scalar(float* __restrict p, const float* __restrict g, float* __restrict m, float* __restrict v, int64_t n,
                 const AdamCoefficients& k) {
  for (int64_t i = 0; i < n; ++i) {
    const float gi = g[i];
    const float mi = k.beta1 * m[i] + (1.0f - k.beta1) * gi;
    const float vi = k.beta2 * v[i] + (1.0f - k.beta2) * gi * gi;
    m[i] = mi;
    v[i] = vi;
    p[i] -= k.step_size * mi / (std::sqrt(vi) * k.inv_sqrt_bc2 + k.eps);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CDM_ADAM_AVX2 1
__attribute__((target("avx2,fma"))) void adam_avx2(float* __restrict p, const float* __restrict g,
                                                   float* __restrict m, float* __restrict v, int64_t n,
                                                   const AdamCoefficients& k) {
  const __m256 b1 = _mm256_set1_ps(k.beta1), c1 = _mm256_set1_ps(1.0f - k.beta1);
  const __m256 b2 = _mm256_set1_ps(k.beta2), c2 = _mm256_set1_ps(1.0f - k.beta2);
  const __m256 ss = _mm256_set1_ps(k.step_size), isb = _mm256_set1_ps(k.inv_sqrt_bc2), eps = _mm256_set1_ps(k.eps);
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 gi = _mm256_loadu_ps(g + i);
    const __m256 mi = _mm256_fmadd_ps(b1, _mm256_loadu_ps(m + i), _mm256_mul_ps(c1, gi));
    const __m256 vi = _mm256_fmadd_ps(b2, _mm256_loadu_ps(v + i), _mm256_mul_ps(c2, _mm256_mul_ps(gi, gi)));
    _mm256_storeu_ps(m + i, mi);
    _mm256_storeu_ps(v + i, vi);
    const __m256 den = _mm256_fmadd_ps(_mm256_sqrt_ps(vi), isb, eps);
    _mm256_storeu_ps(p + i, _mm256_sub_ps(_mm256_loadu_ps(p + i), _mm256_div_ps(_mm256_mul_ps(ss, mi), den)));
  }
  adam_scalar(p + i, g + i, m + i, v + i, n - i, k);
}
bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#endif

}  // namespace

// Adam (Kingma & Ba) with torch::optim::Adam's default update (no weight decay, no AMSGrad) and
// one step count for the group. Contiguous float32 CPU parameters are updated in one pass each
// (AVX2 when the CPU has it); others with tensor ops.
class FusedAdam {
 public:
  FusedAdam(std::vector<torch::Tensor> params, double lr, double beta1 = 0.9, double beta2 = 0.999,
            double eps = 1e-8)
      : params_(std::move(params)), lr_(lr), beta1_(beta1), beta2_(beta2), eps_(eps) {
    torch::NoGradGuard no_grad;
    for (const auto& p : params_) {
      exp_avg_.push_back(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
      exp_avg_sq_.push_back(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
    }
  }

  // Applies one step to every parameter with a gradient.
  void step() {
    torch::NoGradGuard no_grad;
    ++steps_;
    const double bc1 = 1.0 - std::pow(beta1_, static_cast<double>(steps_));
    const double bc2 = 1.0 - std::pow(beta2_, static_cast<double>(steps_));
    const AdamCoefficients k{static_cast<float>(beta1_), static_cast<float>(beta2_), static_cast<float>(lr_ / bc1),
                             static_cast<float>(1.0 / std::sqrt(bc2)), static_cast<float>(eps_)};
    for (size_t i = 0; i < params_.size(); ++i) {
      auto& p = params_[i];
      const auto& g = p.grad();
      if (!g.defined()) continue;
      auto& m = exp_avg_[i];
      auto& v = exp_avg_sq_[i];
      if (p.device().is_cpu() && p.scalar_type() == torch::kFloat && g.scalar_type() == torch::kFloat &&
          p.is_contiguous() && g.is_contiguous()) {
        float* pp = p.data_ptr<float>();
        const float* gp = g.data_ptr<float>();
        float* mp = m.data_ptr<float>();
        float* vp = v.data_ptr<float>();
#ifdef CDM_ADAM_AVX2
        if (cpu_has_avx2()) {
          adam_avx2(pp, gp, mp, vp, p.numel(), k);
          continue;
        }
#endif
        adam_scalar(pp, gp, mp, vp, p.numel(), k);
      } else {
        m.lerp_(g, 1.0 - beta1_);
        v.mul_(beta2_).addcmul_(g, g, 1.0 - beta2_);
        p.addcdiv_(m, v.sqrt().mul_(k.inv_sqrt_bc2).add_(eps_), -static_cast<double>(k.step_size));
      }
    }
  }

  void save(torch::serialize::OutputArchive& archive) const {
    archive.write("steps", c10::IValue(steps_));
    archive.write("count", c10::IValue(static_cast<int64_t>(params_.size())));
    for (size_t i = 0; i < params_.size(); ++i) {
      archive.write("exp_avg" + std::to_string(i), exp_avg_[i]);
      archive.write("exp_avg_sq" + std::to_string(i), exp_avg_sq_[i]);
    }
  }

  // Reads the moments into temporaries and checks every shape; commit() then installs them, so a
  // failed read changes nothing.
  struct Loaded {
    int64_t steps = 0;
    std::vector<torch::Tensor> exp_avg, exp_avg_sq;
  };
  Loaded read(torch::serialize::InputArchive& archive, const std::string& what) const {
    c10::IValue steps, count;
    if (!archive.try_read("steps", steps) || !archive.try_read("count", count) || !steps.isInt() || !count.isInt() ||
        steps.toInt() < 0) {
      throw Error(fmt::format("SacLearner::load: malformed optimiser state '{}'", what));
    }
    if (count.toInt() != static_cast<int64_t>(params_.size())) {
      throw Error(fmt::format("SacLearner::load: optimiser state '{}' covers {} parameters, this learner's has {}",
                              what, count.toInt(), params_.size()));
    }
    Loaded out;
    out.steps = steps.toInt();
    for (size_t i = 0; i < params_.size(); ++i) {
      torch::Tensor m, v;
      if (!archive.try_read("exp_avg" + std::to_string(i), m) ||
          !archive.try_read("exp_avg_sq" + std::to_string(i), v) || m.sizes() != params_[i].sizes() ||
          v.sizes() != params_[i].sizes()) {
        throw Error(fmt::format("SacLearner::load: optimiser state '{}' has missing or misshapen moments", what));
      }
      out.exp_avg.push_back(m.to(params_[i].device(), params_[i].scalar_type()).contiguous());
      out.exp_avg_sq.push_back(v.to(params_[i].device(), params_[i].scalar_type()).contiguous());
    }
    return out;
  }
  void commit(Loaded loaded) {
    steps_ = loaded.steps;
    exp_avg_ = std::move(loaded.exp_avg);
    exp_avg_sq_ = std::move(loaded.exp_avg_sq);
  }

 private:
  std::vector<torch::Tensor> params_, exp_avg_, exp_avg_sq_;
  double lr_, beta1_, beta2_, eps_;
  int64_t steps_ = 0;
};

}  // namespace detail

void SacConfig::visit(config::Visitor& v) {
  v.field("hidden_width", hidden_width, "units per hidden layer of the policy and of each critic",
          config::closed(1, 65536));
  v.field("hidden_layers", hidden_layers, "hidden layers of the policy and of each critic", config::closed(1, 16));
  v.field("lr", lr, "Adam learning rate of the actor, the critics and the temperature", config::open_closed(0, 1));
  v.field("gamma", gamma, "discount factor", config::closed_open(0, 1));
  v.field("tau", tau, "Polyak factor of the target critics per update", config::closed(0, 1));
  v.field("batch_size", batch_size, "transitions per update", config::closed(1, 1 << 24));
  v.field("init_alpha", init_alpha, "initial entropy temperature alpha", config::positive());
  v.field("learn_alpha", learn_alpha, "tune alpha towards the target entropy");
  v.field("target_entropy_auto", target_entropy_auto, "use the target entropy -dim(u)");
  v.field("target_entropy", target_entropy, "target entropy (nats) when target_entropy_auto is false",
          config::closed(-1e6, 1e6));
  v.field("grad_clip", grad_clip, "max global gradient norm per network; 0 disables clipping", config::at_least(0));
  v.field("log_std_min", log_std_min, "lower clamp of the policy's log standard deviation", config::closed(-100, 100));
  v.field("log_std_max", log_std_max, "upper clamp of the policy's log standard deviation", config::closed(-100, 100));
}

void SacConfig::validate() const {
  if (!(log_std_min < log_std_max)) {
    throw ConfigError(fmt::format("config keys 'sac.log_std_min' ({}) and 'sac.log_std_max' ({}): the minimum must "
                                  "be below the maximum",
                                  log_std_min, log_std_max));
  }
}

namespace {

void set_grads_to_none(const std::vector<torch::Tensor>& params) {
  for (const auto& p : params) p.mutable_grad() = torch::Tensor();
}

// Scales the gradients so that their global L2 norm is at most max_norm (no host synchronisation).
void clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm) {
  std::vector<torch::Tensor> norms;
  for (const auto& p : params)
    if (p.grad().defined()) norms.push_back(p.grad().norm());
  if (norms.empty()) return;
  const auto total = torch::stack(norms).norm();
  const auto coef = (total + 1e-6).reciprocal().mul_(max_norm).clamp_max_(1.0);
  for (const auto& p : params)
    if (p.grad().defined()) p.mutable_grad().mul_(coef);
}

std::string shape_of(const torch::Tensor& t) { return t.defined() ? c10::str(t.sizes()) : "undefined"; }

}  // namespace

SacLearner::SacLearner(int64_t obs_dim, int64_t act_dim, const std::vector<double>& act_low,
                       const std::vector<double>& act_high, const SacConfig& config, torch::Device device)
    : obs_dim_(obs_dim), act_dim_(act_dim), config_(config), device_(device) {
  if (obs_dim <= 0 || act_dim <= 0) {
    throw Error(fmt::format("SacLearner: obs_dim ({}) and act_dim ({}) must be positive", obs_dim, act_dim));
  }
  config_.validate();
  if (config_.hidden_width <= 0 || config_.hidden_layers <= 0) {
    throw Error("SacLearner: hidden_width and hidden_layers must be positive");
  }
  target_entropy_ = config_.target_entropy_auto ? -static_cast<double>(act_dim) : config_.target_entropy;
  const std::vector<int64_t> hidden(static_cast<size_t>(config_.hidden_layers), config_.hidden_width);

  models::GaussianPolicyOptions po;
  po.obs_dim = obs_dim;
  po.act_dim = act_dim;
  po.hidden = hidden;
  po.log_std_min = config_.log_std_min;
  po.log_std_max = config_.log_std_max;
  po.act_low = act_low;
  po.act_high = act_high;
  policy_ = models::GaussianPolicy(po);

  models::TwinQOptions qo;
  qo.obs_dim = obs_dim;
  qo.act_dim = act_dim;
  qo.hidden = hidden;
  critic_ = models::TwinQ(qo);
  target_critic_ = models::TwinQ(qo);
  nn::copy_parameters(*critic_, *target_critic_);

  policy_->to(device_);
  critic_->to(device_);
  target_critic_->to(device_);
  for (auto& p : target_critic_->parameters()) p.set_requires_grad(false);
  log_alpha_ = torch::full({1}, std::log(config_.init_alpha), torch::TensorOptions().device(device_))
                   .set_requires_grad(true);

  policy_params_ = policy_->parameters();
  critic_params_ = critic_->parameters();
  target_params_ = target_critic_->parameters();
  actor_opt_ = std::make_unique<detail::FusedAdam>(policy_params_, config_.lr);
  critic_opt_ = std::make_unique<detail::FusedAdam>(critic_params_, config_.lr);
  alpha_opt_ = std::make_unique<detail::FusedAdam>(std::vector<torch::Tensor>{log_alpha_}, config_.lr);
}

SacLearner::~SacLearner() = default;
SacLearner::SacLearner(SacLearner&&) noexcept = default;
SacLearner& SacLearner::operator=(SacLearner&&) noexcept = default;

double SacLearner::alpha() const { return std::exp(log_alpha_.item<double>()); }

void SacLearner::check_batch(const data::Batch& b) const {
  const int64_t n = b.obs.defined() && b.obs.dim() == 2 ? b.obs.size(0) : -1;
  auto ok = [&](const torch::Tensor& t, int64_t width) {
    if (!t.defined() || t.device() != device_ || t.scalar_type() != torch::kFloat) return false;
    if (width == 0) return t.dim() == 1 && t.size(0) == n;
    return t.dim() == 2 && t.size(0) == n && t.size(1) == width;
  };
  if (n <= 0 || !ok(b.obs, obs_dim_) || !ok(b.act, act_dim_) || !ok(b.reward, 0) || !ok(b.next_obs, obs_dim_) ||
      !ok(b.terminated, 0)) {
    throw Error(fmt::format(
        "SacLearner::update: expected float32 tensors on {} shaped obs [B, {}], act [B, {}], reward [B], "
        "next_obs [B, {}], terminated [B] with B > 0; got {}, {}, {}, {}, {}",
        device_.str(), obs_dim_, act_dim_, obs_dim_, shape_of(b.obs), shape_of(b.act), shape_of(b.reward),
        shape_of(b.next_obs), shape_of(b.terminated)));
  }
}

SacStats SacLearner::update(const data::Batch& b, const ExtraPolicyLoss& extra_policy_loss) {
  check_batch(b);
  SacStats stats;
  const auto alpha = log_alpha_.detach().exp();  // [1]
  stats.alpha = alpha.squeeze();

  // Critic: y = r + γ(1 − d)(min_i Q̄_i(s', a') − α log π(a'|s')), a' ~ π(·|s').
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    auto next = policy_->sample(b.next_obs);
    auto soft_value = target_critic_->min_q(b.next_obs, next.action).sub_(next.log_prob.mul_(alpha));
    target = torch::addcmul(b.reward, 1.0 - b.terminated, soft_value, config_.gamma);
  }
  const auto q = critic_->forward(b.obs, b.act);  // [2, B]
  const auto q_loss = (q - target).square().mean() * 2.0;
  set_grads_to_none(critic_params_);
  q_loss.backward();
  if (config_.grad_clip > 0.0) clip_grad_norm(critic_params_, config_.grad_clip);
  critic_opt_->step();
  stats.q_loss = q_loss.detach();

  // Actor: E[α log π(a|s) − min_i Q_i(s, a)] (+ extra), a ~ π(·|s) reparameterised. Gradients are
  // taken with respect to the policy parameters only, so no critic (or other module reached by the
  // extra loss) computes weight gradients.
  auto sample = policy_->sample(b.obs);
  const auto q_pi = critic_->min_q(b.obs, sample.action);
  const auto policy_loss = (alpha * sample.log_prob - q_pi).mean();
  auto actor_loss = policy_loss;
  if (extra_policy_loss) {
    const auto extra = extra_policy_loss(policy_, b.obs);
    if (!extra.defined() || extra.numel() != 1) {
      throw Error("SacLearner::update: the extra policy loss must return a scalar tensor");
    }
    actor_loss = policy_loss + extra.reshape({});
    stats.extra_loss = extra.detach().reshape({});
  } else {
    stats.extra_loss = torch::zeros({}, torch::TensorOptions().device(device_));
  }
  auto grads = torch::autograd::grad({actor_loss}, policy_params_, /*grad_outputs=*/{}, /*retain_graph=*/false,
                                     /*create_graph=*/false, /*allow_unused=*/true);
  for (size_t i = 0; i < policy_params_.size(); ++i) policy_params_[i].mutable_grad() = std::move(grads[i]);
  if (config_.grad_clip > 0.0) clip_grad_norm(policy_params_, config_.grad_clip);
  actor_opt_->step();
  stats.policy_loss = policy_loss.detach();

  // Temperature: J(log α) = −log α·(E[log π] + H̄), whose gradient is −(E[log π] + H̄).
  const auto log_prob_mean = sample.log_prob.detach().mean();
  stats.entropy = -log_prob_mean;
  if (config_.learn_alpha) {
    log_alpha_.mutable_grad() = (-(log_prob_mean + target_entropy_)).reshape({1});
    alpha_opt_->step();
  }

  nn::polyak_update(*critic_, *target_critic_, config_.tau);
  ++updates_;
  return stats;
}

torch::Tensor SacLearner::act(const torch::Tensor& obs, bool deterministic) {
  torch::NoGradGuard no_grad;
  return deterministic ? policy_->mean_action(obs) : policy_->sample(obs).action;
}

void SacLearner::act(const double* obs, double* action, bool deterministic) {
  policy_->act_into(obs, action, deterministic);
}

std::vector<double> SacLearner::act(const std::vector<double>& obs, bool deterministic) {
  if (static_cast<int64_t>(obs.size()) != obs_dim_) {
    throw Error(fmt::format("SacLearner::act: observation has {} values, expected {}", obs.size(), obs_dim_));
  }
  std::vector<double> action(static_cast<size_t>(act_dim_));
  act(obs.data(), action.data(), deterministic);
  return action;
}

namespace {

// Parameters and buffers of a module under index keys, with the count, so that a load can check
// every shape before copying anything.
void write_module(torch::serialize::OutputArchive& archive, const std::string& key, const torch::nn::Module& m) {
  torch::serialize::OutputArchive sub;
  const auto params = m.parameters();
  const auto buffers = m.buffers();
  sub.write("num_params", c10::IValue(static_cast<int64_t>(params.size())));
  sub.write("num_buffers", c10::IValue(static_cast<int64_t>(buffers.size())));
  for (size_t i = 0; i < params.size(); ++i) sub.write("param" + std::to_string(i), params[i].detach());
  for (size_t i = 0; i < buffers.size(); ++i) sub.write("buffer" + std::to_string(i), buffers[i], true);
  archive.write(key, sub);
}

// Reads a module written by write_module(): checks counts and shapes, and that the buffers (the
// policy's action box) are equal; returns the parameter values without copying them yet.
std::vector<torch::Tensor> read_module(torch::serialize::InputArchive& archive, const std::string& key,
                                       const torch::nn::Module& m) {
  torch::serialize::InputArchive sub;
  if (!archive.try_read(key, sub)) throw Error(fmt::format("SacLearner::load: the archive lacks '{}'", key));
  c10::IValue np, nb;
  const auto params = m.parameters();
  const auto buffers = m.buffers();
  if (!sub.try_read("num_params", np) || !sub.try_read("num_buffers", nb) || !np.isInt() || !nb.isInt()) {
    throw Error(fmt::format("SacLearner::load: '{}' is malformed", key));
  }
  if (np.toInt() != static_cast<int64_t>(params.size()) || nb.toInt() != static_cast<int64_t>(buffers.size())) {
    throw Error(fmt::format("SacLearner::load: '{}' has {} parameters and {} buffers, this learner has {} and {}", key,
                            np.toInt(), nb.toInt(), params.size(), buffers.size()));
  }
  std::vector<torch::Tensor> values;
  for (size_t i = 0; i < params.size(); ++i) {
    torch::Tensor t;
    if (!sub.try_read("param" + std::to_string(i), t)) {
      throw Error(fmt::format("SacLearner::load: '{}' lacks parameter {}", key, i));
    }
    if (t.sizes() != params[i].sizes()) {
      throw Error(fmt::format("SacLearner::load: '{}' parameter {} has shape {}, this learner's has {}", key, i,
                              shape_of(t), shape_of(params[i])));
    }
    values.push_back(t);
  }
  for (size_t i = 0; i < buffers.size(); ++i) {
    torch::Tensor t;
    if (!sub.try_read("buffer" + std::to_string(i), t, true)) {
      throw Error(fmt::format("SacLearner::load: '{}' lacks buffer {}", key, i));
    }
    if (t.sizes() != buffers[i].sizes() || !torch::equal(t.to(buffers[i].device(), buffers[i].scalar_type()), buffers[i])) {
      throw Error(fmt::format("SacLearner::load: '{}' buffer {} (the action bounds) differs from this learner's", key,
                              i));
    }
  }
  return values;
}

void copy_into(const std::vector<torch::Tensor>& values, const std::vector<torch::Tensor>& params) {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params.size(); ++i) const_cast<torch::Tensor&>(params[i]).copy_(values[i]);
}

}  // namespace

void SacLearner::save(torch::serialize::OutputArchive& archive) const {
  archive.write("obs_dim", c10::IValue(obs_dim_));
  archive.write("act_dim", c10::IValue(act_dim_));
  archive.write("hidden_width", c10::IValue(static_cast<int64_t>(config_.hidden_width)));
  archive.write("hidden_layers", c10::IValue(static_cast<int64_t>(config_.hidden_layers)));
  archive.write("updates", c10::IValue(updates_));
  write_module(archive, "policy", *policy_);
  write_module(archive, "critic", *critic_);
  write_module(archive, "target_critic", *target_critic_);
  archive.write("log_alpha", log_alpha_.detach());
  torch::serialize::OutputArchive actor_opt, critic_opt, alpha_opt;
  actor_opt_->save(actor_opt);
  critic_opt_->save(critic_opt);
  alpha_opt_->save(alpha_opt);
  archive.write("actor_opt", actor_opt);
  archive.write("critic_opt", critic_opt);
  archive.write("alpha_opt", alpha_opt);
}

void SacLearner::load(torch::serialize::InputArchive& archive) {
  c10::IValue obs_dim, act_dim, width, layers, updates;
  if (!archive.try_read("obs_dim", obs_dim) || !archive.try_read("act_dim", act_dim) ||
      !archive.try_read("hidden_width", width) || !archive.try_read("hidden_layers", layers) ||
      !archive.try_read("updates", updates) || !obs_dim.isInt() || !act_dim.isInt() || !width.isInt() ||
      !layers.isInt() || !updates.isInt()) {
    throw Error("SacLearner::load: the archive holds no SAC learner (missing or mistyped entries)");
  }
  if (obs_dim.toInt() != obs_dim_ || act_dim.toInt() != act_dim_ || width.toInt() != config_.hidden_width ||
      layers.toInt() != config_.hidden_layers) {
    throw Error(fmt::format(
        "SacLearner::load: the archive holds a learner with obs_dim {}, act_dim {}, {} hidden layers of {}; this "
        "learner has obs_dim {}, act_dim {}, {} hidden layers of {}",
        obs_dim.toInt(), act_dim.toInt(), layers.toInt(), width.toInt(), obs_dim_, act_dim_, config_.hidden_layers,
        config_.hidden_width));
  }
  const auto policy_values = read_module(archive, "policy", *policy_);
  const auto critic_values = read_module(archive, "critic", *critic_);
  const auto target_values = read_module(archive, "target_critic", *target_critic_);
  torch::Tensor log_alpha;
  if (!archive.try_read("log_alpha", log_alpha) || log_alpha.sizes() != log_alpha_.sizes()) {
    throw Error("SacLearner::load: missing or malformed 'log_alpha'");
  }
  torch::serialize::InputArchive actor_ar, critic_ar, alpha_ar;
  if (!archive.try_read("actor_opt", actor_ar) || !archive.try_read("critic_opt", critic_ar) ||
      !archive.try_read("alpha_opt", alpha_ar)) {
    throw Error("SacLearner::load: the archive lacks optimiser states");
  }
  auto actor_state = actor_opt_->read(actor_ar, "actor_opt");
  auto critic_state = critic_opt_->read(critic_ar, "critic_opt");
  auto alpha_state = alpha_opt_->read(alpha_ar, "alpha_opt");
  copy_into(policy_values, policy_params_);
  copy_into(critic_values, critic_params_);
  copy_into(target_values, target_params_);
  {
    torch::NoGradGuard no_grad;
    log_alpha_.copy_(log_alpha);
  }
  actor_opt_->commit(std::move(actor_state));
  critic_opt_->commit(std::move(critic_state));
  alpha_opt_->commit(std::move(alpha_state));
  updates_ = updates.toInt();
}

}  // namespace cdm::agents
