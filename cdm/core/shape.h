#pragma once
// Tensor shapes in messages.

#include <string>

#include <torch/types.h>

namespace cdm {

// "[2, 3]", or "undefined".
inline std::string shape_of(const torch::Tensor& t) { return t.defined() ? c10::str(t.sizes()) : "undefined"; }

}  // namespace cdm
