# PPO as published for MuJoCo (Schulman et al. 2017, Table 3; SB3's PPO defaults n_steps 2048,
# batch_size 64, n_epochs 10; CleanRL ppo_continuous_action.py num_steps 2048, num_minibatches 32):
# one environment, horizon 2,048, 10 epochs of minibatches of 64 (32 per rollout), Adam 3e-4, γ 0.99,
# GAE λ 0.95, an evaluation every 5 rollouts.
schedule:
  rollout_steps: 2048
  num_envs: 1
ppo:
  minibatches: 32
eval:
  every: 5
  episodes: 10
