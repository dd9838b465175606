#pragma once
// Fixed-capacity ring buffer of transitions in preallocated contiguous float32 CPU tensors.

#include <cstdint>
#include <string>

#include <torch/torch.h>

#include "cdm/core/random.h"
#include "cdm/data/batch.h"

namespace cdm::data {

// Transitions (s, a, r, s', terminated) in a ring: once full, each insert overwrites the oldest row.
// Storage is allocated once at construction (pages are touched only when written). Sampling draws
// indices from a caller-owned cdm::Rng, so a seeded, checkpointed Rng reproduces the batches.
class ReplayBuffer {
 public:
  // Default capacity (transitions), the paper's replay size.
  static constexpr int64_t kDefaultCapacity = 1'000'000;

  // Buffer for `obs_dim` observations and `act_dim` actions; all three > 0.
  ReplayBuffer(int64_t obs_dim, int64_t act_dim, int64_t capacity = kDefaultCapacity);
  // Copies would share the storage tensors; moving is allowed.
  ReplayBuffer(const ReplayBuffer&) = delete;
  ReplayBuffer& operator=(const ReplayBuffer&) = delete;
  ReplayBuffer(ReplayBuffer&&) = default;
  ReplayBuffer& operator=(ReplayBuffer&&) = default;

  // Appends one transition (obs_dim, act_dim and obs_dim values), converted to float32; O(1),
  // allocation-free.
  void add(const double* obs, const double* act, double reward, const double* next_obs, bool terminated);
  // Appends N transitions: obs [N, n], act [N, m], reward [N], next_obs [N, n], terminated [N]
  // (bool or 0/1 floating), any device. N > capacity keeps the last `capacity` rows.
  void add_batch(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& reward,
                 const torch::Tensor& next_obs, const torch::Tensor& terminated);
  // add_batch() of the fields of a Batch with a leading batch dimension.
  void add_batch(const Batch& batch);
  // Drops every transition (storage is kept).
  void clear();

  // B indices uniform over the stored rows, with replacement; int64 [B] on the CPU.
  torch::Tensor sample_indices(int64_t batch_size, Rng& rng) const;
  // K·B indices, an independent uniform draw for each of the K members (bootstrap); int64 [K, B].
  torch::Tensor sample_bootstrap_indices(int64_t members, int64_t batch_size, Rng& rng) const;
  // Rows at `indices` (int64, any shape S, values in [0, size())): fields of shape S×[n], S×[m],
  // S, S×[n], S, copied to `device`.
  Batch gather(const torch::Tensor& indices, const torch::Device& device = torch::kCPU) const;
  // gather(sample_indices(B)): a [B]-batch.
  Batch sample(int64_t batch_size, Rng& rng, const torch::Device& device = torch::kCPU) const;
  // gather(sample_bootstrap_indices(K, B)): fields [K, B, n], [K, B, m], [K, B], [K, B, n], [K, B].
  Batch sample_bootstrap(int64_t members, int64_t batch_size, Rng& rng,
                         const torch::Device& device = torch::kCPU) const;
  // Views (no copy) of every stored row, in storage order, e.g. for fitting normalisers. Later
  // inserts overwrite them in place.
  Batch stored() const;

  int64_t size() const { return size_; }
  int64_t capacity() const { return capacity_; }
  int64_t obs_dim() const { return obs_dim_; }
  int64_t act_dim() const { return act_dim_; }
  // Row that the next insert writes.
  int64_t position() const { return pos_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == capacity_; }

  // Writes the dims, the capacity, the insertion position and the filled rows.
  void save(torch::serialize::OutputArchive& archive) const;
  // Reads what save() wrote. Other dims (or a malformed archive) throw cdm::Error and leave the
  // buffer unchanged. With the same capacity the layout is restored exactly; with another
  // capacity the rows are kept in insertion order (the newest `capacity` when they do not fit).
  void load(torch::serialize::InputArchive& archive);
  // save() to a file, written atomically (cdm/core/atomic_file.h).
  void save(const std::string& path) const;
  // load() from a file; an unreadable file throws cdm::InputError.
  void load(const std::string& path);

 private:
  void add_rows(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& reward,
                const torch::Tensor& next_obs, const torch::Tensor& terminated);

  int64_t obs_dim_, act_dim_, capacity_;
  int64_t size_ = 0, pos_ = 0;
  torch::Tensor obs_, act_, reward_, next_obs_, terminated_;  // [C, n], [C, m], [C], [C, n], [C]
};

}  // namespace cdm::data
