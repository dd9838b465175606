# The default preset: CDM's `efficient` schedule (cdm/efficient.yaml) with C3M's condition in place
# of CDM's contraction term, so the two differ only in the metric and the condition. The model and
# W are trained every 250 env steps, SAC updates after every env step learn from model rollouts
# mixed with real data, and the policy's CCM term joins every fourth update; C3M's metric
# (1 x 128 tanh, w_lb = 0.1, w_ub = 10) and the defaults of the `ccm` section.
schedule:
  warmup_steps: 1000
  iteration_steps: 250
  updates_per_step: 1
  model_updates: 100
  metric_updates: 25
  policy_updates: 0
  batch_size: 256
  rollout_batch: 2000
  rollout_horizon: 5
  model_retain_iterations: 5
  real_ratio: 0.1
  stability_every: 4
eval:
  every: 1
  episodes: 10
sac:
  lr: 0.001
  grad_clip: 1.0
