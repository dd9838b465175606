# MBPO as published, following the original code throughout (Janner et al. 2019; jannerm/mbpo
# examples/config/<env>/0.py, mbpo/algorithms/mbpo.py, mbpo/models/constructor.py and bnn.py; the
# SAC of examples/development/variants.py):
#   - 5,000 exploration steps (n_initial_exploration_steps); the model retrained every 250 env steps
#     (model_train_freq) on all real data until an epoch is the sixth in a row without a 1 %
#     improvement of any member's hold-out MSE (bnn.py `_save_best`: improvement > 0.01, stop when
#     epochs since the last update > max_epochs_since_update = 5: patience 6 here), 20 % hold-out of at
#     most 5,000 rows (holdout_ratio 0.2, max_logging 5000), batch 256, Adam 1e-3;
#   - 400 × 250 = 100,000 rollouts (rollout_batch_size 100e3) after each training, their length by
#     the rollout schedule [20, 150, 1, 1] (k = 1 throughout) counted in epochs of 1,000 env steps
#     (epoch_length) after the exploration; the model buffer keeps the last epoch
#     (model_retain_epochs 1);
#   - 20 SAC updates per env step (n_train_repeat; HalfCheetah 40, its own file) on batches of
#     which 5 % are real (real_ratio 0.05); SAC 2 × 256, Adam 3e-4, batch 256, γ 0.99, τ 5e-3,
#     target entropy −dim(u) ('auto'; jannerm sets −3 for HalfCheetah and Walker2d, their files);
#   - the model: 7 members (num_networks), 5 elites (num_elites), 4 × 200 swish/SiLU, log-variance
#     bounds learned (bnn.py: max_logvar and min_logvar are trained, with the 0.01 penalty).
# Two departures, where the project's trainer (mbrl-lib's ModelTrainer) cannot say jannerm's form:
# jannerm's weight decay is an L2 term per layer on the weights (2.5e-5, 5e-5, 7.5e-5, 7.5e-5,
# 1e-4 from input to output), here one Adam weight decay for every parameter, mbrl-lib's 1e-5
# (overrides/mbpo_halfcheetah.yaml: model_wd 0.00001); and jannerm keeps each member's own best
# weights, here the weights of the last epoch in which any member improved (mbrl-lib).
schedule:
  warmup_steps: 5000
  iteration_steps: 250
  updates_per_step: 20
  policy_updates: 0
  rollout_batch: 100000
  rollout_min_length: 1
  rollout_max_length: 1
  rollout_min_epoch: 20
  rollout_max_epoch: 150
  epoch_steps: 1000
  model_retain_epochs: 1
  real_ratio: 0.05
sac:
  hidden_width: 256
  hidden_layers: 2
  lr: 0.0003
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  target_entropy_auto: true
model:
  members: 7
  elites: 5
  hidden: 200
  layers: 4
  propagation: ts1
  learn_logvar_bounds: true
model_train:
  lr: 0.001
  weight_decay: 0.00001
  batch_size: 256
  holdout_ratio: 0.2
  max_holdout: 5000
  patience: 6
  improvement: 0.01
  max_epochs: 0
eval:
  every: 4
  episodes: 10
