algo: "sac"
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
  every: 1
  episodes: 10
  checkpoint_every: 1
  video_every: 0
log:
  tensorboard: true
schedule:
  warmup_steps: 5000
  iteration_steps: 5000
  updates_per_step: 1
  policy_updates: 0
  replay_capacity: 1000000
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
