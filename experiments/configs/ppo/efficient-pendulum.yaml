# Pendulum: rl-baselines3-zoo's tuned PPO for Pendulum-v1 (hyperparams/ppo.yml: 4 environments ×
# 1,024 steps, minibatches of 64, 10 epochs, γ 0.9, GAE λ 0.95, learning rate 1e-3, clip 0.2,
# normalisation on). rl-zoo also explores with gSDE (state-dependent noise); this PPO's exploration is
# the state-independent Gaussian of SB3's and CleanRL's default PPO (log-std a learned vector).
schedule:
  rollout_steps: 4096
  num_envs: 4
ppo:
  gamma: 0.9
  lr: 0.001
  minibatches: 64
