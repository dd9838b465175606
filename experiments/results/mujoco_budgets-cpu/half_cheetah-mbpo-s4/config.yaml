algo: "mbpo"
steps: 100000
seed: 4
device: "auto"
threads: 1
env:
  name: "half_cheetah"
  max_episode_steps: 0
  reset_noise: 1
  version: 4
  cost: false
  cost_threshold: 0
eval:
  every: 5
  episodes: 10
  checkpoint_every: 1
  video_every: 0
log:
  tensorboard: true
schedule:
  warmup_steps: 5000
  iteration_steps: 1000
  updates_per_step: 3
  policy_updates: 0
  replay_capacity: 1000000
  rollout_batch: 40000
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
  init_alpha: 1
  learn_alpha: true
  target_entropy_auto: false
  target_entropy: -3
  grad_clip: 0
  log_std_min: -20
  log_std_max: 2
  direct_gradients: true
model:
  members: 7
  elites: 5
  hidden: 200
  layers: 4
  propagation: "ts1"
  logvar_bound_penalty: 0.01
  noise: 0
  learn_logvar_bounds: true
model_train:
  lr: 0.001
  weight_decay: 1e-05
  batch_size: 256
  holdout_ratio: 0.2
  max_holdout: 5000
  patience: 5
  improvement: 0.01
  max_epochs: 5
  bootstrap: true
