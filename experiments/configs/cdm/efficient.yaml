# The default preset, scheduled as MBPO schedules it (jannerm/mbpo; docs/algorithms.md): the
# model and the metric are trained every fixed number of env steps, and SAC updates after every env
# step learn from model rollouts mixed with real data; the paper's networks (Section 7.1.3) and
# contraction settings.
# One SAC update per env step, with the closed-loop stability term on every fourth, keeps a
# 15,000-step Pendulum run within 10 minutes on two cores (MBPO runs 10-40 per step).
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
