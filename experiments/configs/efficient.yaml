# The default preset: the model and the metric are trained every fixed number of env steps and
# several SAC updates run per env step on model rollouts mixed with real data, as MBPO schedules
# it (BASELINES.md), with the paper's networks (Section 7.1.3) and contraction settings.
schedule:
  warmup_steps: 1000
  iteration_steps: 250
  updates_per_step: 10
  model_updates: 200
  metric_updates: 50
  policy_updates: 0
  batch_size: 256
  rollout_batch: 2000
  rollout_horizon: 5
  model_retain_iterations: 5
  real_ratio: 0.1
  eval_every: 4
  eval_episodes: 10
sac:
  lr: 0.001
  grad_clip: 1.0
