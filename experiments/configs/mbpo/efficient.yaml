# The default preset: MBPO's schedule (the model retrained every 250 env steps until early stopping,
# rollouts of length 1 from real start states, SAC on model data with 5 % real data) sized for a
# two-core CPU: 1,000 random steps as for SAC on classic control, 5 SAC updates per env step instead
# of 20 (each costs ≈ 7 ms on one core, so 20 would make a 10,000-step Pendulum run ≈ 25 minutes),
# 10,000 rollouts per model training instead of 100,000 (8 new model transitions per SAC update
# instead of 20), model fits capped at 25 epochs. Measured (docs/results.md): 10,000 Pendulum steps end at
# −166.6, −140.1, −173.4 (seeds 0–2, 757–835 s each); with 10 updates per env step seed 0 reached
# −119.6 after 7,000 steps at twice the SAC cost.
# The published model of jannerm/mbpo (mbpo/models/constructor.py, bnn.py): 7 members, 5 elites,
# 4 × 200 SiLU, log-variance bounds learned.
schedule:
  warmup_steps: 1000
  iteration_steps: 250
  updates_per_step: 5
  rollout_batch: 10000
  epoch_steps: 1000
  model_retain_epochs: 1
  real_ratio: 0.05
model_train:
  max_epochs: 25
eval:
  every: 1
  episodes: 10
model:
  learn_logvar_bounds: true
