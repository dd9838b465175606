#pragma once
// The policy's stability regulariser and its adaptive weight β_stab (paper Section 4.4).

#include <torch/torch.h>

#include "cdm/contraction/displacement.h"
#include "cdm/contraction/energy.h"
#include "cdm/contraction/losses.h"
#include "cdm/core/config.h"

namespace cdm::contraction {

// β_stab^{k+1} = β_stab^k·decay if the evaluation return improved, ·increase otherwise, kept in [min, max].
// Fields are documented once, in visit() (`cdm config --markdown`).
struct StabilityConfig : config::Section {
  double beta_stab_init = 0.1;
  double beta_stab_min = 0.05;
  double beta_stab_max = 2.0;
  double decay = 0.995;
  double increase = 1.02;
  bool adaptive = true;
  void visit(config::Visitor& v) override;
  void validate() const override;
};

class AdaptiveStabilityWeight {
 public:
  explicit AdaptiveStabilityWeight(const StabilityConfig& config);
  double value() const { return value_; }
  // Adapts the weight to a new evaluation return (the first return only sets the reference).
  void update(double eval_return);

  // Checkpoint state.
  struct State {
    double value = 0.0;
    double last_return = 0.0;
    bool has_return = false;
  };
  State state() const { return {value_, last_return_, has_return_}; }
  void set_state(const State& s);

 private:
  StabilityConfig config_;
  double value_;
  double last_return_ = 0.0;
  bool has_return_ = false;
};

// The contraction hinge of the (closed-loop) displacements at states x, differentiable in the
// controller's and the model's parameters; the metric enters as a fixed weight (its parameters
// receive no gradient). With the open loop the controller does not enter at all. `tangents` as for
// propagate().
torch::Tensor policy_stability_term(models::ContractionMetric& metric, const Dynamics& f, const Controller& controller,
                                    const torch::Tensor& x, const torch::Tensor& act, const DisplacementConfig& disp,
                                    const ContractionLossConfig& loss, double beta, const Tangents& tangents = {});

}  // namespace cdm::contraction
