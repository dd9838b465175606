#include "cdm/nn/serialize.h"

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/core/shape.h"

namespace cdm::nn {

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

std::vector<torch::Tensor> read_module(torch::serialize::InputArchive& archive, const std::string& key,
                                       const torch::nn::Module& m) {
  torch::serialize::InputArchive sub;
  if (!archive.try_read(key, sub)) throw Error(fmt::format("the archive lacks '{}'", key));
  c10::IValue np, nb;
  const auto params = m.parameters();
  const auto buffers = m.buffers();
  if (!sub.try_read("num_params", np) || !sub.try_read("num_buffers", nb) || !np.isInt() || !nb.isInt()) {
    throw Error(fmt::format("'{}' is malformed", key));
  }
  if (np.toInt() != static_cast<int64_t>(params.size()) || nb.toInt() != static_cast<int64_t>(buffers.size())) {
    throw Error(fmt::format("'{}' has {} parameters and {} buffers, this module has {} and {}", key, np.toInt(),
                            nb.toInt(), params.size(), buffers.size()));
  }
  std::vector<torch::Tensor> values;
  for (size_t i = 0; i < params.size(); ++i) {
    torch::Tensor t;
    if (!sub.try_read("param" + std::to_string(i), t)) throw Error(fmt::format("'{}' lacks parameter {}", key, i));
    if (t.sizes() != params[i].sizes()) {
      throw Error(fmt::format("'{}' parameter {} has shape {}, this module's has {}", key, i, shape_of(t),
                              shape_of(params[i])));
    }
    values.push_back(t);
  }
  for (size_t i = 0; i < buffers.size(); ++i) {
    torch::Tensor t;
    if (!sub.try_read("buffer" + std::to_string(i), t, true)) throw Error(fmt::format("'{}' lacks buffer {}", key, i));
    if (t.sizes() != buffers[i].sizes() ||
        !torch::equal(t.to(buffers[i].device(), buffers[i].scalar_type()), buffers[i])) {
      throw Error(fmt::format("'{}' buffer {} differs from this module's", key, i));
    }
  }
  return values;
}

void copy_into(const std::vector<torch::Tensor>& values, const std::vector<torch::Tensor>& params) {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params.size(); ++i) const_cast<torch::Tensor&>(params[i]).copy_(values[i]);
}

}  // namespace cdm::nn
