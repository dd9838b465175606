algo: "ppo"
steps: 10000
seed: 2
device: "auto"
threads: 1
env:
  name: "pendulum"
  max_episode_steps: 0
  reset_noise: 1
  version: 4
  cost: false
  cost_threshold: 0
eval:
  every: 5
  episodes: 10
  checkpoint_every: 1
schedule:
  rollout_steps: 4096
  num_envs: 4
  normalize_obs: true
  normalize_reward: true
  clip_obs: 10
  clip_reward: 10
ppo:
  hidden_width: 64
  hidden_layers: 2
  lr: 0.001
  anneal_lr: false
  gamma: 0.9
  gae_lambda: 0.95
  clip: 0.2
  epochs: 10
  minibatches: 64
  entropy_coef: 0
  value_coef: 0.5
  max_grad_norm: 0.5
  init_log_std: 0
  target_kl: 0
