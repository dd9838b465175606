algo: ppo
schedule:
  rollout_steps: 2048
  num_envs: 8
  normalize_obs: true
  normalize_reward: true
eval:
  every: 5
  episodes: 10
