algo: "ppo"
steps: 5000
seed: 2
device: "auto"
threads: 1
env:
  name: "cartpole_continuous"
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
  rollout_steps: 2048
  num_envs: 8
  normalize_obs: true
  normalize_reward: true
  clip_obs: 10
  clip_reward: 10
ppo:
  hidden_width: 64
  hidden_layers: 2
  lr: 0.0003
  anneal_lr: false
  gamma: 0.99
  gae_lambda: 0.95
  clip: 0.2
  epochs: 10
  minibatches: 32
  entropy_coef: 0
  value_coef: 0.5
  max_grad_norm: 0.5
  init_log_std: 0
  target_kl: 0
