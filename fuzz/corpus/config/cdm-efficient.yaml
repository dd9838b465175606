algo: cdm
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
