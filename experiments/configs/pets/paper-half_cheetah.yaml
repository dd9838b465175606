# HalfCheetah as in mbrl-lib's current overrides/pets_halfcheetah.yaml (after its normalisation fix,
# commit c6ebdec): 1,000-step trials (trial_length 1000: the random first trial and the model refit
# every 1,000 env steps, freq_train_model 1000), the model trained with Adam 2.8e-4 (model_lr
# 0.00028), weight decay 1e-4 (model_wd 0.00010), batch 32 (model_batch_size), 12 epochs with
# patience 12 (num_epochs_train_model, patience), no hold-out (validation_ratio 0), and CEM with
# horizon 30 (planning_horizon), 5 iterations, population 400, elite ratio 0.16, α 0.12
# (cem_num_iters, cem_population_size, cem_elite_ratio, cem_alpha). mbrl-lib's file also
# preprocesses the observation (obs_process_fn: the angles as sin/cos) and uses the known reward;
# the project's PETS uses each environment's known reward and its raw observations.
schedule:
  warmup_steps: 1000
  train_every: 1000
planner:
  horizon: 30
  population: 400
  elite_ratio: 0.16
  iterations: 5
  alpha: 0.12
model_train:
  lr: 0.00028
  weight_decay: 0.0001
  batch_size: 32
  holdout_ratio: 0.0
  max_epochs: 12
  patience: 12
eval:
  every: 1
  episodes: 1
