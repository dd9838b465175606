# The paper's method as written: its protocol (Appendix C.2, as cdm/paper.yaml) with every setting
# the paper states literally, where cdm/paper.yaml takes the project's reading (docs/design.md).
# Key by key, literal (the paper's text):
#   contraction.loss_form: difference   Eq. 16, (1/β)·softplus(β·(E_{t+1} − α²E_t)), in the
#                                       energies' own units (cdm/paper: the same gap in units of the
#                                       batch's mean E_t, since energies of σ = 0.01 are O(1e-4))
#   displacement.method: finite_difference   δx_{t+1} = f(x + ξ, u) − f(x, u) (cdm/paper: exact JVP)
#   displacement.loop: open             the action held fixed, u = the transition's own action
#                                       (cdm/paper: closed loop, u' = π(x + ξ))
#   metric.max_eigenvalue: 0            M = LLᵀ + εI with no upper bound (cdm/paper: λ_max ≤ 10)
#   schedule.stability_every: 1, schedule.stability_batch: 256
#                                       the policy term on every policy update, over its whole batch
#   model.sampling: weighted_mean       model rollouts through the combined model Σ_k w_k f_k
#                                       (cdm/paper: a random member per row, as MBPO)
#   displacement.reduce: weighted       E_{t+1} of the combined model (the default already)
# Kept from cdm/paper (the paper does not say otherwise): J(π) estimated by SAC on 5-step model
# rollouts mixed with real data (50 %), the schedule and the optimisers of Appendix C.2.
# With the open loop the policy term has no gradient in π: E_t = ξᵀM(x)ξ and E_{t+1} = δᵀM(x')δ
# with δ and x' from the transition's own action do not depend on π
# (Stability.ClosedLoopTermReachesThePolicyOpenLoopDoesNot in tests/contraction/contraction_test.cpp).
# This variant therefore measures SAC on the combined model's rollouts with a metric learned beside
# it: a contraction term that cannot act on the policy.
schedule:
  warmup_steps: 5000
  iteration_steps: 2000
  updates_per_step: 0
  model_updates: 50
  metric_updates: 25
  policy_updates: 50
  batch_size: 256
  rollout_batch: 256
  rollout_horizon: 5
  model_retain_iterations: 10
  real_ratio: 0.5
  replay_capacity: 1000000
  stability_every: 1
  stability_batch: 256
eval:
  every: 1
  episodes: 10
sac:
  lr: 0.001
  batch_size: 256
  grad_clip: 1.0
model_optim:
  lr: 0.001
  grad_clip: 1.0
metric_optim:
  lr: 0.001
  grad_clip: 1.0
contraction:
  alpha: 0.95
  loss_form: difference
  lambda_sym: 0.01
  lambda_eig: 0.001
displacement:
  sigma: 0.01
  method: finite_difference
  loop: open
  reduce: weighted
stability:
  beta_stab_init: 0.1
metric:
  max_eigenvalue: 0
model:
  sampling: weighted_mean
