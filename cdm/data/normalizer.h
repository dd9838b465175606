#pragma once
// Per-feature running mean and variance, for normalising model inputs and targets.

#include <cstdint>

#include <torch/torch.h>

namespace cdm::data {

// Running statistics of d features, merged batch by batch with Chan's parallel formula.
//
// The statistics are kept in float64 on the CPU; float32 copies of the mean and the floored
// standard deviation live on the chosen device for normalize()/denormalize(). The variance is the
// population variance (divisor N). Before any data the normaliser is the identity (mean 0, std 1).
class RunningNormalizer {
 public:
  // Default floor of the standard deviation, in the features' own units.
  static constexpr double kDefaultMinStd = 1e-3;

  // `dim` > 0 features; the std used to normalise is max(std, min_std), min_std > 0.
  explicit RunningNormalizer(int64_t dim, double min_std = kDefaultMinStd,
                             torch::Device device = torch::kCPU);

  // Merges the rows of x [N, dim] (any device, any floating type) into the statistics.
  // N = 0 is a no-op; a wrong shape or a non-finite value throws cdm::Error.
  void update(const torch::Tensor& x);
  // Replaces the statistics by those of x [N, dim], N ≥ 1.
  void fit(const torch::Tensor& x);
  // Forgets all data (back to the identity).
  void reset();

  // (x − mean) / std over the last dimension; x is [..., dim] on the normaliser's device.
  torch::Tensor normalize(const torch::Tensor& x) const;
  // x·std + mean, the inverse of normalize().
  torch::Tensor denormalize(const torch::Tensor& x) const;
  // Scales a normalised difference back to feature units (x·std, no shift).
  torch::Tensor denormalize_scale(const torch::Tensor& x) const;

  // Moves the float32 copies used by normalize() to `device`.
  void to(torch::Device device);

  int64_t dim() const { return dim_; }
  double min_std() const { return min_std_; }
  // Number of rows merged so far.
  double count() const { return count_; }
  torch::Device device() const { return device_; }
  // Float32 mean [dim] on the device.
  const torch::Tensor& mean() const { return mean_f_; }
  // Float32 floored standard deviation [dim] on the device.
  const torch::Tensor& std() const { return std_f_; }
  // Float64 mean [dim] on the CPU.
  const torch::Tensor& mean_f64() const { return mean_; }
  // Float64 population variance [dim] on the CPU (ones before any data).
  torch::Tensor var_f64() const;

  // Writes dim, min_std, count, mean and the sum of squared deviations.
  void save(torch::serialize::OutputArchive& archive) const;
  // Reads what save() wrote; a different dim or a malformed archive throws cdm::Error and
  // leaves the statistics unchanged.
  void load(torch::serialize::InputArchive& archive);

 private:
  void check_rows(const torch::Tensor& x, const char* what) const;
  void refresh();

  int64_t dim_;
  double min_std_;
  torch::Device device_;
  double count_ = 0.0;
  torch::Tensor mean_;    // [dim] float64, CPU
  torch::Tensor m2_;      // [dim] float64, CPU: Σ (x − mean)²
  torch::Tensor mean_f_;  // [dim] float32, device_
  torch::Tensor std_f_;   // [dim] float32, device_
};

// The divisor of a network's input normalisation for features of spread `std`: `std` itself, but
// 1 where the spread is below kConstantSpread (1e-5): such a feature (Reacher's fingertip-to-target
// height) is numerically constant, and is centred without being scaled, as mbrl-lib's Normalizer
// does for float32 data. Scaled by its tiny spread, a model's small error in it, or a virtual
// displacement along it, would be magnified a million times.
constexpr double kConstantSpread = 1e-5;
torch::Tensor input_scale(const torch::Tensor& std);

}  // namespace cdm::data
