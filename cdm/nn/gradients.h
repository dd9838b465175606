#pragma once
// Gradient utilities shared by every learner.

#include <vector>

#include <torch/torch.h>

namespace cdm::nn {

// Scales the gradients of `params` so that their global L2 norm is at most `max_norm`
// (coefficient min(1, max_norm / (‖g‖ + 1e-6)), as torch.nn.utils.clip_grad_norm_); parameters
// without a gradient are skipped; max_norm ≤ 0 does nothing. Dense float32 CPU gradients are
// clipped in place with two vectorised passes (the norm summed in double, no tensor op); others
// with tensor ops and no host synchronisation.
void clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm);

// Sets every gradient of `params` to undefined.
void set_grads_to_none(const std::vector<torch::Tensor>& params);

// For the backward passes of fused nodes that run on raw buffers (their results carry no graph): a
// backward pass that records one (create_graph) would get second-order gradients that silently miss
// such a node, so it is refused with a cdm::Error naming `what`.
void refuse_second_order(const char* what);

}  // namespace cdm::nn
