# CDM's paper protocol (cdm/paper.yaml, Appendix C.2) with C3M's condition in place of CDM's
# contraction term: 5,000 random warm-up steps, 10 episodes per iteration, 50 ensemble / 25 metric /
# 50 policy updates per iteration, batch 256, learning rate 1e-3, gradient-norm clip 1.0, buffer 1M,
# alpha = 0.95; C3M's metric (1 x 128 tanh, w_lb = 0.1, w_ub = 10). iteration_steps is 10 episodes
# of the 200-step tasks.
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
ccm:
  alpha: 0.95
