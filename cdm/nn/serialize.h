#pragma once
// Module (de)serialisation into checkpoint archives, checked before anything is copied.

#include <string>
#include <vector>

#include <torch/torch.h>

namespace cdm::nn {

// Writes the parameters and buffers of `m` under `key`, by index, with their counts.
void write_module(torch::serialize::OutputArchive& archive, const std::string& key, const torch::nn::Module& m);

// Reads a module written by write_module() without changing `m`: checks the counts and every
// shape, and that the buffers equal those of `m` (buffers hold fixed facts such as an action box);
// returns the parameter values. Anything missing or different throws cdm::Error naming `key`.
std::vector<torch::Tensor> read_module(torch::serialize::InputArchive& archive, const std::string& key,
                                       const torch::nn::Module& m);

// Copies values (as returned by read_module()) into the parameters, without autograd.
void copy_into(const std::vector<torch::Tensor>& values, const std::vector<torch::Tensor>& params);

}  // namespace cdm::nn
