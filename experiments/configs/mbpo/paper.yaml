# MBPO as published (Janner et al. 2019, jannerm/mbpo; facebookresearch/mbrl-lib
# conf/algorithm/mbpo.yaml and overrides/mbpo_*.yaml; BASELINES.md): 5,000 exploration steps,
# the model retrained every 250 env steps on all real data until 5 epochs pass without a 1 %
# improvement (20 % hold-out, at most 5,000 rows), 400 × 250 = 100,000 rollouts of length 1 after
# each training, the model buffer keeping the last epoch (1,000 env steps) of rollouts, 20 SAC
# updates per env step on batches with 5 % real data (the original; mbrl-lib uses 0).
# Model: 7 members, 5 elites, 4 × 200 SiLU, Adam 1e-3, weight decay 1e-5 (mbrl-lib), batch 256.
schedule:
  warmup_steps: 5000
  iteration_steps: 250
  updates_per_step: 20
  policy_updates: 0
  rollout_batch: 100000
  rollout_min_length: 1
  rollout_max_length: 1
  rollout_min_epoch: 20
  rollout_max_epoch: 100
  epoch_steps: 1000
  model_retain_epochs: 1
  real_ratio: 0.05
model:
  members: 7
  elites: 5
  hidden: 200
  layers: 4
  propagation: ts1
model_train:
  lr: 0.001
  weight_decay: 0.00001
  batch_size: 256
  holdout_ratio: 0.2
  max_holdout: 5000
  patience: 5
  improvement: 0.01
  max_epochs: 0
eval:
  every: 4
  episodes: 10
