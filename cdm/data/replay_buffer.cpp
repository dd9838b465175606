#include "cdm/data/replay_buffer.h"

#include <algorithm>

#include <fmt/format.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/error.h"
#include "cdm/core/shape.h"

namespace cdm::data {

ReplayBuffer::ReplayBuffer(int64_t obs_dim, int64_t act_dim, int64_t capacity)
    : obs_dim_(obs_dim), act_dim_(act_dim), capacity_(capacity) {
  if (obs_dim <= 0 || act_dim <= 0 || capacity <= 0) {
    throw Error(fmt::format("ReplayBuffer: obs_dim ({}), act_dim ({}) and capacity ({}) must be positive", obs_dim,
                            act_dim, capacity));
  }
  const auto f = torch::TensorOptions().dtype(torch::kFloat).device(torch::kCPU);
  obs_ = torch::empty({capacity, obs_dim}, f);
  act_ = torch::empty({capacity, act_dim}, f);
  reward_ = torch::empty({capacity}, f);
  next_obs_ = torch::empty({capacity, obs_dim}, f);
  terminated_ = torch::empty({capacity}, f);
}

void ReplayBuffer::add(const double* obs, const double* act, double reward, const double* next_obs,
                       bool terminated) {
  float* o = obs_.data_ptr<float>() + pos_ * obs_dim_;
  float* no = next_obs_.data_ptr<float>() + pos_ * obs_dim_;
  float* a = act_.data_ptr<float>() + pos_ * act_dim_;
  for (int64_t j = 0; j < obs_dim_; ++j) {
    o[j] = static_cast<float>(obs[j]);
    no[j] = static_cast<float>(next_obs[j]);
  }
  for (int64_t j = 0; j < act_dim_; ++j) a[j] = static_cast<float>(act[j]);
  reward_.data_ptr<float>()[pos_] = static_cast<float>(reward);
  terminated_.data_ptr<float>()[pos_] = terminated ? 1.0f : 0.0f;
  pos_ = pos_ + 1 == capacity_ ? 0 : pos_ + 1;
  if (size_ < capacity_) ++size_;
}

namespace {

torch::Tensor cpu_float(const torch::Tensor& t) {
  return t.detach().to(torch::kCPU, torch::kFloat).contiguous();
}

}  // namespace

void ReplayBuffer::add_batch(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& reward,
                             const torch::Tensor& next_obs, const torch::Tensor& terminated) {
  const int64_t n = obs.defined() && obs.dim() == 2 ? obs.size(0) : -1;
  auto rows_ok = [n](const torch::Tensor& t, int64_t width) {
    if (!t.defined()) return false;
    if (width == 0) return t.dim() == 1 && t.size(0) == n;
    return t.dim() == 2 && t.size(0) == n && t.size(1) == width;
  };
  if (n < 0 || !rows_ok(obs, obs_dim_) || !rows_ok(act, act_dim_) || !rows_ok(reward, 0) ||
      !rows_ok(next_obs, obs_dim_) || !rows_ok(terminated, 0)) {
    throw Error(fmt::format(
        "ReplayBuffer::add_batch: expected obs [N, {0}], act [N, {1}], reward [N], next_obs [N, {0}], "
        "terminated [N]; got {2}, {3}, {4}, {5}, {6}",
        obs_dim_, act_dim_, shape_of(obs), shape_of(act), shape_of(reward), shape_of(next_obs),
        shape_of(terminated)));
  }
  if (n == 0) return;
  torch::NoGradGuard no_grad;
  const int64_t keep = std::min(n, capacity_);
  const int64_t from = n - keep;
  // Rows that would be overwritten within this batch are skipped, leaving the layout that n single
  // inserts leave.
  pos_ = (pos_ + from) % capacity_;
  add_rows(cpu_float(obs.narrow(0, from, keep)), cpu_float(act.narrow(0, from, keep)),
           cpu_float(reward.narrow(0, from, keep)), cpu_float(next_obs.narrow(0, from, keep)),
           cpu_float(terminated.narrow(0, from, keep)));
}

void ReplayBuffer::add_batch(const Batch& b) { add_batch(b.obs, b.act, b.reward, b.next_obs, b.terminated); }

void ReplayBuffer::add_rows(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& reward,
                            const torch::Tensor& next_obs, const torch::Tensor& terminated) {
  const int64_t n = obs.size(0);  // ≤ capacity_
  int64_t done = 0;
  while (done < n) {
    const int64_t chunk = std::min(n - done, capacity_ - pos_);
    obs_.narrow(0, pos_, chunk).copy_(obs.narrow(0, done, chunk));
    act_.narrow(0, pos_, chunk).copy_(act.narrow(0, done, chunk));
    reward_.narrow(0, pos_, chunk).copy_(reward.narrow(0, done, chunk));
    next_obs_.narrow(0, pos_, chunk).copy_(next_obs.narrow(0, done, chunk));
    terminated_.narrow(0, pos_, chunk).copy_(terminated.narrow(0, done, chunk));
    done += chunk;
    pos_ = (pos_ + chunk) % capacity_;
  }
  size_ = std::min(capacity_, size_ + n);
}

void ReplayBuffer::clear() {
  size_ = 0;
  pos_ = 0;
}

torch::Tensor ReplayBuffer::sample_indices(int64_t batch_size, Rng& rng) const {
  return sample_bootstrap_indices(1, batch_size, rng).view({batch_size});
}

torch::Tensor ReplayBuffer::sample_bootstrap_indices(int64_t members, int64_t batch_size, Rng& rng) const {
  if (size_ == 0) throw Error("ReplayBuffer: cannot sample from an empty buffer");
  if (members <= 0 || batch_size <= 0) {
    throw Error(fmt::format("ReplayBuffer: members ({}) and batch size ({}) must be positive", members, batch_size));
  }
  auto idx = torch::empty({members, batch_size}, torch::kLong);
  int64_t* p = idx.data_ptr<int64_t>();
  const auto n = static_cast<uint64_t>(size_);
  for (int64_t i = 0, total = members * batch_size; i < total; ++i) p[i] = static_cast<int64_t>(rng.below(n));
  return idx;
}

Batch ReplayBuffer::gather(const torch::Tensor& indices, const torch::Device& device) const {
  if (!indices.defined() || indices.scalar_type() != torch::kLong) {
    throw Error("ReplayBuffer::gather: indices must be an int64 tensor");
  }
  const auto flat = indices.to(torch::kCPU).contiguous().view({-1});
  const int64_t* p = flat.data_ptr<int64_t>();
  for (int64_t i = 0, n = flat.numel(); i < n; ++i) {
    if (p[i] < 0 || p[i] >= size_) {
      throw Error(fmt::format("ReplayBuffer::gather: index {} outside the {} stored rows", p[i], size_));
    }
  }
  std::vector<int64_t> shape(indices.sizes().begin(), indices.sizes().end());
  std::vector<int64_t> shape_obs = shape, shape_act = shape;
  shape_obs.push_back(obs_dim_);
  shape_act.push_back(act_dim_);
  Batch b;
  b.obs = obs_.index_select(0, flat).view(shape_obs).to(device);
  b.act = act_.index_select(0, flat).view(shape_act).to(device);
  b.reward = reward_.index_select(0, flat).view(shape).to(device);
  b.next_obs = next_obs_.index_select(0, flat).view(shape_obs).to(device);
  b.terminated = terminated_.index_select(0, flat).view(shape).to(device);
  return b;
}

Batch ReplayBuffer::sample(int64_t batch_size, Rng& rng, const torch::Device& device) const {
  return gather(sample_indices(batch_size, rng), device);
}

Batch ReplayBuffer::sample_bootstrap(int64_t members, int64_t batch_size, Rng& rng,
                                     const torch::Device& device) const {
  return gather(sample_bootstrap_indices(members, batch_size, rng), device);
}

Batch ReplayBuffer::stored() const {
  return {obs_.narrow(0, 0, size_), act_.narrow(0, 0, size_), reward_.narrow(0, 0, size_),
          next_obs_.narrow(0, 0, size_), terminated_.narrow(0, 0, size_)};
}

void ReplayBuffer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("obs_dim", c10::IValue(obs_dim_));
  archive.write("act_dim", c10::IValue(act_dim_));
  archive.write("capacity", c10::IValue(capacity_));
  archive.write("size", c10::IValue(size_));
  archive.write("position", c10::IValue(pos_));
  // Clones, so that only the filled rows are written (a view would carry the whole storage).
  archive.write("obs", obs_.narrow(0, 0, size_).clone());
  archive.write("act", act_.narrow(0, 0, size_).clone());
  archive.write("reward", reward_.narrow(0, 0, size_).clone());
  archive.write("next_obs", next_obs_.narrow(0, 0, size_).clone());
  archive.write("terminated", terminated_.narrow(0, 0, size_).clone());
}

void ReplayBuffer::load(torch::serialize::InputArchive& archive) {
  c10::IValue obs_dim, act_dim, capacity, size, position;
  if (!archive.try_read("obs_dim", obs_dim) || !archive.try_read("act_dim", act_dim) ||
      !archive.try_read("capacity", capacity) || !archive.try_read("size", size) ||
      !archive.try_read("position", position) || !obs_dim.isInt() || !act_dim.isInt() || !capacity.isInt() ||
      !size.isInt() || !position.isInt()) {
    throw Error("ReplayBuffer::load: the archive holds no replay buffer (missing or mistyped entries)");
  }
  if (obs_dim.toInt() != obs_dim_ || act_dim.toInt() != act_dim_) {
    throw Error(fmt::format(
        "ReplayBuffer::load: the archive holds transitions with obs_dim {} and act_dim {}; this buffer has "
        "obs_dim {} and act_dim {}",
        obs_dim.toInt(), act_dim.toInt(), obs_dim_, act_dim_));
  }
  const int64_t cap = capacity.toInt(), n = size.toInt(), pos = position.toInt();
  if (cap <= 0 || n < 0 || n > cap || pos < 0 || pos >= cap || (n < cap && pos != n)) {
    throw Error(fmt::format("ReplayBuffer::load: inconsistent archive (capacity {}, size {}, position {})", cap, n,
                            pos));
  }
  torch::Tensor obs, act, reward, next_obs, terminated;
  if (!archive.try_read("obs", obs) || !archive.try_read("act", act) || !archive.try_read("reward", reward) ||
      !archive.try_read("next_obs", next_obs) || !archive.try_read("terminated", terminated)) {
    throw Error("ReplayBuffer::load: the archive lacks transition tensors");
  }
  auto shaped = [n](const torch::Tensor& t, int64_t width) {
    if (t.scalar_type() != torch::kFloat) return false;
    if (width == 0) return t.dim() == 1 && t.size(0) == n;
    return t.dim() == 2 && t.size(0) == n && t.size(1) == width;
  };
  if (!shaped(obs, obs_dim_) || !shaped(act, act_dim_) || !shaped(reward, 0) || !shaped(next_obs, obs_dim_) ||
      !shaped(terminated, 0)) {
    throw Error(fmt::format("ReplayBuffer::load: transition tensors do not match size {} and the dims", n));
  }
  torch::NoGradGuard no_grad;
  clear();
  if (n == 0) return;
  if (cap == capacity_) {
    obs_.narrow(0, 0, n).copy_(obs);
    act_.narrow(0, 0, n).copy_(act);
    reward_.narrow(0, 0, n).copy_(reward);
    next_obs_.narrow(0, 0, n).copy_(next_obs);
    terminated_.narrow(0, 0, n).copy_(terminated);
    size_ = n;
    pos_ = pos;
    return;
  }
  // Insertion order: oldest row first (a full ring's oldest row is at `position`).
  auto chrono = [&](const torch::Tensor& t) {
    const auto ordered = n < cap ? t : torch::cat({t.narrow(0, pos, n - pos), t.narrow(0, 0, pos)});
    const int64_t keep = std::min(n, capacity_);
    return ordered.narrow(0, n - keep, keep).contiguous();
  };
  add_rows(chrono(obs), chrono(act), chrono(reward), chrono(next_obs), chrono(terminated));
}

void ReplayBuffer::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  save(archive);
  write_archive_atomic(path, archive);
}

void ReplayBuffer::load(const std::string& path) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw InputError(fmt::format("ReplayBuffer: cannot read '{}': {}", path, e.what_without_backtrace()));
  }
  load(archive);
}

}  // namespace cdm::data
