algo: "td3"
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
  warmup_steps: 25000
  iteration_steps: 5000
  updates_per_step: 1
  policy_updates: 0
  replay_capacity: 1000000
td3:
  hidden_width: 256
  hidden_layers: 2
  lr: 0.0003
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  exploration_noise: 0.1
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
