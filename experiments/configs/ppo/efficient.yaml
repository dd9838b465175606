# PPO's default preset: the published settings (SB3's PPO and CleanRL's ppo_continuous_action.py:
# 2 × 64 tanh, Adam 3e-4, 2,048 steps per rollout, 10 epochs of 32 minibatches, γ 0.99, GAE λ 0.95, clip 0.2, entropy 0,
# value coefficient 0.5, max grad norm 0.5, observation and reward normalisation), the rollout
# collected from 8 environments at once (256 steps each: one batched policy call per step), an
# evaluation every 5 rollouts.
schedule:
  rollout_steps: 2048
  num_envs: 8
  normalize_obs: true
  normalize_reward: true
eval:
  every: 5
  episodes: 10
