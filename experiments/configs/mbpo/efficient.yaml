# The default preset: MBPO's schedule (the model retrained every 250 env steps, rollouts of length 1
# from real start states, SAC on model data) sized for a two-core CPU: 1,000 random steps as for
# SAC on classic control, 10 SAC updates per env step instead of 20, 10,000 rollouts per model
# training instead of 100,000, model fits capped at 25 epochs. The published model (7 members,
# 5 elites, 4 × 200 SiLU).
schedule:
  warmup_steps: 1000
  iteration_steps: 250
  updates_per_step: 10
  rollout_batch: 10000
  epoch_steps: 1000
  model_retain_epochs: 1
  real_ratio: 0.05
model_train:
  max_epochs: 25
eval:
  every: 4
  episodes: 10
