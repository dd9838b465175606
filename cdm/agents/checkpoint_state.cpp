#include "cdm/agents/checkpoint_state.h"

#include <cmath>
#include <cstring>

#include <fmt/format.h>
#include <torch/torch.h>

#include "cdm/core/error.h"

namespace cdm::agents {

torch::Tensor rng_state_to_tensor(const Rng::State& s) {
  auto t = torch::zeros({6}, torch::kLong);
  for (int i = 0; i < 4; ++i) t[i] = static_cast<int64_t>(s.s[static_cast<size_t>(i)]);
  t[4] = s.has_spare ? 1 : 0;
  int64_t bits = 0;
  std::memcpy(&bits, &s.spare, sizeof bits);
  t[5] = bits;
  return t;
}

Rng::State rng_state_from_tensor(const torch::Tensor& t) {
  if (!t.defined() || t.numel() != 6 || t.scalar_type() != torch::kLong) {
    throw Error("checkpoint: malformed random-generator state");
  }
  Rng::State s;
  for (int i = 0; i < 4; ++i) s.s[static_cast<size_t>(i)] = static_cast<uint64_t>(t[i].item<int64_t>());
  s.has_spare = t[4].item<int64_t>() != 0;
  const int64_t bits = t[5].item<int64_t>();
  std::memcpy(&s.spare, &bits, sizeof bits);
  return s;
}

torch::Tensor env_snapshot_tensor(const envs::Env& env) {
  const auto bytes = envs::snapshot_bytes(env);
  auto t = torch::empty({static_cast<int64_t>(bytes.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<uint8_t>(), bytes.data(), bytes.size());
  return t;
}

void restore_env_snapshot(envs::Env& env, const torch::Tensor& snapshot, const std::string& what) {
  if (!snapshot.defined() || snapshot.dim() != 1 || snapshot.scalar_type() != torch::kUInt8) {
    throw Error(what + ": malformed (not a byte vector)");
  }
  const auto t = snapshot.contiguous();
  const auto* p = t.data_ptr<uint8_t>();
  envs::restore_bytes(env, std::vector<uint8_t>(p, p + t.numel()), what);
}

torch::Tensor doubles_tensor(const std::vector<double>& values) {
  return torch::tensor(values, torch::kDouble);
}

std::vector<double> doubles_from_tensor(const torch::Tensor& t, size_t expected, const std::string& what) {
  if (!t.defined() || t.dim() != 1 || t.scalar_type() != torch::kDouble ||
      static_cast<size_t>(t.numel()) != expected) {
    throw Error(fmt::format("{}: malformed (expected {} float64 values)", what, expected));
  }
  const auto c = t.contiguous();
  const auto* p = c.data_ptr<double>();
  return {p, p + expected};
}

int count_from_double(double value, const std::string& what) {
  if (!(value >= 0.0 && value < 2147483648.0) || value != std::floor(value)) {
    throw Error(fmt::format("{}: {} is not a count", what, value));
  }
  return static_cast<int>(value);
}

}  // namespace cdm::agents
