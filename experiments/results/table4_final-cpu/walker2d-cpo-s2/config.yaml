algo: "cpo"
steps: 5000
seed: 2
device: "auto"
threads: 1
env:
  name: "walker2d"
  max_episode_steps: 0
  reset_noise: 1
  version: 4
  cost: true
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
cpo:
  hidden_width: 64
  hidden_layers: 2
  gamma: 0.99
  gae_lambda: 0.95
  cost_gamma: 0.99
  cost_lambda: 0.95
  cost_limit: 25
  max_kl: 0.01
  cg_iters: 10
  cg_damping: 0.1
  backtrack_iters: 15
  backtrack_coef: 0.8
  value_lr: 0.001
  value_epochs: 10
  value_minibatches: 16
  init_log_std: 0
