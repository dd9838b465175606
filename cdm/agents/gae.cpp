#include "cdm/agents/gae.h"

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/core/shape.h"

namespace cdm::agents {

torch::Tensor gae(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& next_values,
                  const torch::Tensor& terminated, const torch::Tensor& episode_end, double gamma, double lambda) {
  for (const auto* t : {&values, &next_values, &terminated, &episode_end}) {
    if (!t->defined() || t->sizes() != rewards.sizes() || rewards.dim() != 2) {
      throw Error(fmt::format("gae: every input must be [T, N] like the rewards {}; got {}", shape_of(rewards),
                              shape_of(*t)));
    }
  }
  auto cpu = [](const torch::Tensor& t) { return t.detach().to(torch::kCPU, torch::kDouble).contiguous(); };
  const auto r = cpu(rewards), v = cpu(values), nv = cpu(next_values), term = cpu(terminated), end = cpu(episode_end);
  const int64_t T = r.size(0), N = r.size(1);
  auto adv = torch::zeros({T, N}, torch::kDouble);
  const auto ra = r.accessor<double, 2>(), va = v.accessor<double, 2>(), nva = nv.accessor<double, 2>(),
             ta = term.accessor<double, 2>(), ea = end.accessor<double, 2>();
  auto aa = adv.accessor<double, 2>();
  for (int64_t n = 0; n < N; ++n) {
    double next_adv = 0.0;
    for (int64_t t = T - 1; t >= 0; --t) {
      const double delta = ra[t][n] + gamma * (1.0 - ta[t][n]) * nva[t][n] - va[t][n];
      const double carry = (t == T - 1 || ea[t][n] != 0.0) ? 0.0 : next_adv;
      next_adv = delta + gamma * lambda * carry;
      aa[t][n] = next_adv;
    }
  }
  return adv.to(torch::TensorOptions().dtype(torch::kFloat).device(rewards.device()));
}

}  // namespace cdm::agents
