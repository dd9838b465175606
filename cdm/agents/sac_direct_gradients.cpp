#include "cdm/agents/sac_direct_gradients.h"

#include <algorithm>

#include "cdm/core/error.h"
#include "cdm/nn/ensemble_linear.h"
#include "cdm/nn/gemm.h"

namespace cdm::agents {
namespace {

bool plain_float_cpu(const torch::Tensor& t) {
  return t.defined() && t.device().is_cpu() && t.scalar_type() == torch::kFloat && t.is_contiguous();
}

// The parameter's .grad as a contiguous float32 buffer of its shape (made once, then reused).
float* grad_buffer(const torch::Tensor& p) {
  auto& g = const_cast<torch::Tensor&>(p).mutable_grad();
  if (!g.defined() || g.sizes() != p.sizes() || !plain_float_cpu(g)) g = torch::zeros_like(p, torch::MemoryFormat::Contiguous);
  return g.data_ptr<float>();
}

std::vector<const torch::nn::Linear::Impl*> policy_linears(const models::GaussianPolicy& policy) {
  std::vector<const torch::nn::Linear::Impl*> out;
  const auto children = policy->net()->children();
  for (size_t i = 0; i < children.size(); ++i) {
    const auto* lin = children[i]->as<torch::nn::Linear>();
    if (lin == nullptr) return {};
    out.push_back(lin);
    if (i + 1 < children.size()) {
      if (children[i + 1]->as<torch::nn::ReLU>() == nullptr) return {};
      ++i;
    }
  }
  return out;
}

std::vector<nn::EnsembleLinearImpl*> critic_layers(const models::TwinQ& q) {
  std::vector<nn::EnsembleLinearImpl*> out;
  for (const auto& child : q->children()) {
    auto* layer = child->as<nn::EnsembleLinear>();
    if (layer == nullptr) return {};
    out.push_back(layer);
  }
  return out;
}

// The networks' layers, when they allow the direct path: float32 contiguous CPU parameters, a policy
// of Linear layers with biases and ReLU between them, two-member critics ending in one output.
struct Layers {
  std::vector<const torch::nn::Linear::Impl*> policy;
  std::vector<nn::EnsembleLinearImpl*> critic, target;
};

bool collect(const models::GaussianPolicy& policy, const models::TwinQ& critic, const models::TwinQ& target,
             Layers& out) {
  out.policy = policy_linears(policy);
  out.critic = critic_layers(critic);
  out.target = critic_layers(target);
  if (out.policy.empty() || out.critic.empty() || out.critic.size() != out.target.size() ||
      out.critic.back()->out != 1 || !plain_float_cpu(policy->center) || !plain_float_cpu(policy->scale)) {
    return false;
  }
  for (const auto* lin : out.policy) {
    if (!lin->bias.defined() || !plain_float_cpu(lin->weight) || !plain_float_cpu(lin->bias)) return false;
  }
  for (const auto* layers : {&out.critic, &out.target}) {
    for (const auto* layer : *layers) {
      if (layer->members != 2 || !plain_float_cpu(layer->weight) || !plain_float_cpu(layer->bias)) return false;
    }
  }
  return true;
}

}  // namespace

SacDirectGradients::SacDirectGradients(models::GaussianPolicy policy, models::TwinQ critic,
                                       models::TwinQ target_critic)
    : policy_(std::move(policy)), critic_(std::move(critic)), target_(std::move(target_critic)) {
  if (!supports(policy_, critic_, target_)) {
    throw Error("SacDirectGradients: the networks are not float32 CPU Linear/ReLU networks with two critics");
  }
  obs_dim_ = policy_->options().obs_dim;
  act_dim_ = policy_->options().act_dim;
}

bool SacDirectGradients::supports(const models::GaussianPolicy& policy, const models::TwinQ& critic,
                                  const models::TwinQ& target_critic) {
  Layers layers;
  return collect(policy, critic, target_critic, layers);
}

// The parameters' current buffers (a load() copies into them, but .grad may have been replaced or
// dropped by the autograd path in between), after the checks of supports(): one walk over the
// networks per update.
bool SacDirectGradients::bind() {
  Layers layers;
  if (!collect(policy_, critic_, target_, layers)) return false;
  pi_.layers.clear();
  for (const auto* lin : layers.policy) {
    pi_.layers.push_back({lin->weight.data_ptr<float>(), lin->bias.data_ptr<float>(), grad_buffer(lin->weight),
                          grad_buffer(lin->bias), lin->weight.size(1), lin->weight.size(0), false});
  }
  const auto bind_twin = [](const std::vector<nn::EnsembleLinearImpl*>& layers, Net* nets, bool grads) {
    for (int k = 0; k < 2; ++k) nets[k].layers.clear();
    for (auto* layer : layers) {
      const int64_t in = layer->in, out = layer->out;
      float* gw = grads ? grad_buffer(layer->weight) : nullptr;
      float* gb = grads ? grad_buffer(layer->bias) : nullptr;
      for (int64_t k = 0; k < 2; ++k) {
        nets[k].layers.push_back({layer->weight.data_ptr<float>() + k * in * out,
                                  layer->bias.data_ptr<float>() + k * out, gw != nullptr ? gw + k * in * out : nullptr,
                                  gb != nullptr ? gb + k * out : nullptr, in, out, true});
      }
    }
  };
  bind_twin(layers.critic, q_, true);
  bind_twin(layers.target, target_q_, false);
  return true;
}

void SacDirectGradients::Net::forward(const float* x, int64_t B) {
  act.resize(layers.size());
  const float* h = x;
  for (size_t l = 0; l < layers.size(); ++l) {
    const Layer& y = layers[l];
    auto& z = act[l];
    z.resize(static_cast<size_t>(B * y.out));
    nn::sgemm('N', y.in_out ? 'N' : 'T', B, y.out, y.in, 1.0f, h, y.in, y.w, y.in_out ? y.out : y.in, 0.0f, z.data(),
              y.out);
    float* p = z.data();
    const bool hidden = l + 1 < layers.size();
    for (int64_t i = 0; i < B; ++i, p += y.out) {
      if (hidden) {
        for (int64_t j = 0; j < y.out; ++j) p[j] = std::max(p[j] + y.b[j], 0.0f);
      } else {
        for (int64_t j = 0; j < y.out; ++j) p[j] += y.b[j];
      }
    }
    h = z.data();
  }
}

void SacDirectGradients::Net::backward(const float* x, const float* d_out, int64_t B, bool weights, bool input) {
  int64_t widest = 0;
  for (const auto& y : layers) widest = std::max(widest, std::max(y.in, y.out));
  grad_a.resize(static_cast<size_t>(B * widest));
  grad_b.resize(static_cast<size_t>(B * widest));
  grad_in.resize(static_cast<size_t>(B * layers.front().in));
  const float* g = d_out;  // gradient at layer l's pre-activation, [B, out]
  for (size_t l = layers.size(); l-- > 0;) {
    const Layer& y = layers[l];
    const float* h = l > 0 ? act[l - 1].data() : x;
    if (weights) {
      if (y.in_out) {
        nn::sgemm('T', 'N', y.in, y.out, B, 1.0f, h, y.in, g, y.out, 0.0f, y.gw, y.out);
      } else {
        nn::sgemm('T', 'N', y.out, y.in, B, 1.0f, g, y.out, h, y.in, 0.0f, y.gw, y.in);
      }
      std::fill(y.gb, y.gb + y.out, 0.0f);
      for (int64_t i = 0; i < B; ++i) {
        const float* row = g + i * y.out;
        for (int64_t j = 0; j < y.out; ++j) y.gb[j] += row[j];
      }
    }
    if (l == 0 && !input) break;
    float* dst = l == 0 ? grad_in.data() : (g == grad_a.data() ? grad_b.data() : grad_a.data());
    if (y.in_out) {
      nn::sgemm('N', 'T', B, y.in, y.out, 1.0f, g, y.out, y.w, y.out, 0.0f, dst, y.in);
    } else {
      nn::sgemm('N', 'N', B, y.in, y.out, 1.0f, g, y.out, y.w, y.in, 0.0f, dst, y.in);
    }
    if (l > 0) {
      // Through the ReLU of layer l − 1 (its gradient where the output is positive).
      const float* a = act[l - 1].data();
      for (int64_t i = 0; i < B * y.in; ++i) dst[i] = a[i] > 0.0f ? dst[i] : 0.0f;
    }
    g = dst;
  }
}

void SacDirectGradients::fill_input(std::vector<float>& xa, const float* s, const float* a, int64_t B, int64_t n,
                                    int64_t m) {
  xa.resize(static_cast<size_t>(B * (n + m)));
  for (int64_t i = 0; i < B; ++i) {
    std::copy_n(s + i * n, n, xa.data() + i * (n + m));
    std::copy_n(a + i * m, m, xa.data() + i * (n + m) + n);
  }
}

void SacDirectGradients::sample(const float* obs, int64_t B, Net& policy, torch::Tensor& eps,
                                std::vector<float>& action, std::vector<float>& log_prob) {
  const int64_t m = act_dim_;
  policy.forward(obs, B);
  const float* out = policy.act.back().data();
  // GaussianPolicy::sample's draw: ε [B, m] from LibTorch's generator.
  eps = torch::randn({B, m});
  action.resize(static_cast<size_t>(B * m));
  log_prob.resize(static_cast<size_t>(B));
  const auto& o = policy_->options();
  models::GaussianPolicyImpl::sample_rows(out, 2 * m, out + m, 2 * m, eps.data_ptr<float>(),
                                          policy_->center.data_ptr<float>(), policy_->scale.data_ptr<float>(), B, m,
                                          o.log_std_min, o.log_std_max, action.data(), log_prob.data(), nullptr);
}

double SacDirectGradients::critic(const data::Batch& batch, float alpha, float gamma) {
  const int64_t B = batch.obs.size(0), n = obs_dim_, m = act_dim_;
  const auto obs = batch.obs.contiguous(), act = batch.act.contiguous(), next = batch.next_obs.contiguous();
  const auto reward = batch.reward.contiguous(), terminated = batch.terminated.contiguous();
  const float *r = reward.data_ptr<float>(), *d = terminated.data_ptr<float>();

  // y = r + γ(1 − d)(min_i Q̄_i(s', a') − α log π(a'|s')).
  sample(next.data_ptr<float>(), B, pi_, eps_, action_, log_prob_);
  fill_input(xa_, next.data_ptr<float>(), action_.data(), B, n, m);
  target_q_[0].forward(xa_.data(), B);
  target_q_[1].forward(xa_.data(), B);
  const float *t0 = target_q_[0].act.back().data(), *t1 = target_q_[1].act.back().data();
  target_y_.resize(static_cast<size_t>(B));
  for (int64_t i = 0; i < B; ++i) {
    target_y_[i] = r[i] + gamma * (1.0f - d[i]) * (std::min(t0[i], t1[i]) - alpha * log_prob_[i]);
  }

  // MSE(Q_1, y) + MSE(Q_2, y): d/dQ_k = 2 (Q_k − y) / B.
  fill_input(xa_, obs.data_ptr<float>(), act.data_ptr<float>(), B, n, m);
  d_q_.resize(static_cast<size_t>(B));
  double loss = 0.0;
  for (auto& q : q_) {
    q.forward(xa_.data(), B);
    const float* v = q.act.back().data();
    for (int64_t i = 0; i < B; ++i) {
      const float diff = v[i] - target_y_[i];
      loss += static_cast<double>(diff) * diff;
      d_q_[i] = 2.0f * diff / static_cast<float>(B);
    }
    q.backward(xa_.data(), d_q_.data(), B, /*weights=*/true, /*input=*/false);
  }
  return loss / static_cast<double>(B);
}

SacDirectGradients::ActorResult SacDirectGradients::actor(const data::Batch& batch, float alpha) {
  const int64_t B = batch.obs.size(0), n = obs_dim_, m = act_dim_;
  const auto obs = batch.obs.contiguous();
  const float* s = obs.data_ptr<float>();
  sample(s, B, pi_, eps_, action_, log_prob_);
  fill_input(xa_, s, action_.data(), B, n, m);
  q_[0].forward(xa_.data(), B);
  q_[1].forward(xa_.data(), B);
  const float *q0 = q_[0].act.back().data(), *q1 = q_[1].act.back().data();

  // E[α log π − min_i Q_i]: the minimum's gradient goes to the critic that attains it (the first on a tie).
  std::vector<float>& d0 = d_q_;
  std::vector<float>& d1 = target_y_;
  d0.resize(static_cast<size_t>(B));
  d1.resize(static_cast<size_t>(B));
  const float inv_b = 1.0f / static_cast<float>(B);
  double loss = 0.0, log_prob_sum = 0.0;
  for (int64_t i = 0; i < B; ++i) {
    const bool second = q1[i] < q0[i];
    loss += static_cast<double>(alpha * log_prob_[i] - (second ? q1[i] : q0[i]));
    log_prob_sum += log_prob_[i];
    d0[i] = second ? 0.0f : -inv_b;
    d1[i] = second ? -inv_b : 0.0f;
  }
  q_[0].backward(xa_.data(), d0.data(), B, /*weights=*/false, /*input=*/true);
  q_[1].backward(xa_.data(), d1.data(), B, /*weights=*/false, /*input=*/true);
  g_action_.resize(static_cast<size_t>(B * m));
  g_log_prob_.assign(static_cast<size_t>(B), alpha * inv_b);
  const float *ga0 = q_[0].grad_in.data(), *ga1 = q_[1].grad_in.data();
  for (int64_t i = 0; i < B; ++i) {
    for (int64_t j = 0; j < m; ++j) g_action_[i * m + j] = ga0[i * (n + m) + n + j] + ga1[i * (n + m) + n + j];
  }

  // Through the squashed sample into the network's outputs [mean, raw log-std], then the network.
  d_out_.resize(static_cast<size_t>(B * 2 * m));
  const float* out = pi_.act.back().data();
  const auto& o = policy_->options();
  models::GaussianPolicyImpl::sample_rows_backward(out, 2 * m, out + m, 2 * m, eps_.data_ptr<float>(),
                                                   policy_->scale.data_ptr<float>(), B, m, o.log_std_min,
                                                   o.log_std_max, g_action_.data(), g_log_prob_.data(), nullptr,
                                                   d_out_.data(), 2 * m, d_out_.data() + m, 2 * m);
  pi_.backward(s, d_out_.data(), B, /*weights=*/true, /*input=*/false);
  return {loss / static_cast<double>(B), log_prob_sum / static_cast<double>(B)};
}

}  // namespace cdm::agents
