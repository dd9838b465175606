algo: "cdm"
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
  every: 20
  episodes: 10
  checkpoint_every: 1
  video_every: 0
log:
  tensorboard: true
schedule:
  warmup_steps: 1000
  iteration_steps: 250
  updates_per_step: 1
  policy_updates: 0
  replay_capacity: 1000000
  model_updates: 100
  metric_updates: 25
  batch_size: 256
  rollout_batch: 2000
  rollout_horizon: 5
  model_retain_iterations: 5
  real_ratio: 0.1
  stability_batch: 256
  stability_every: 1
sac:
  hidden_width: 256
  hidden_layers: 2
  lr: 0.001
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  init_alpha: 1
  learn_alpha: true
  target_entropy_auto: true
  target_entropy: -1
  grad_clip: 1
  log_std_min: -20
  log_std_max: 2
  direct_gradients: true
model:
  members: 5
  hidden: 256
  layers: 3
  batch_norm: true
  dropout: 0.1
  learn_weights: true
  sampling: "weighted_mean"
  noise: 0
model_optim:
  lr: 0.001
  weight_decay: 0
  grad_clip: 1
metric:
  hidden: 128
  layers: 2
  epsilon: 0.001
  diag_offset: 0.01
  offdiag_scale: 0.1
  max_eigenvalue: 0
  fixed_identity: false
metric_optim:
  lr: 0.001
  weight_decay: 0
  grad_clip: 1
contraction:
  alpha: 0.95
  loss_form: "difference"
  beta_start: 1
  beta_end: 100
  beta_anneal_updates: 5000
  lambda_sym: 0.01
  lambda_eig: 0.001
  regularize_metric: true
displacement:
  sigma: 0.01
  method: "finite_difference"
  loop: "open"
  reduce: "weighted"
stability:
  beta_stab_init: 0.1
  beta_stab_min: 0.05
  beta_stab_max: 2
  decay: 0.995
  increase: 1.02
  adaptive: true
