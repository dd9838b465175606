# TD3 as published (Fujimoto et al. 2018; sfujim/TD3 main.py: start_timesteps 25e3, eval_freq 5e3,
# one train call per env step): 25,000 random start steps, one update per env step, an evaluation of
# 10 episodes every 5,000 env steps.
schedule:
  warmup_steps: 25000
  iteration_steps: 5000
  updates_per_step: 1
  policy_updates: 0
eval:
  every: 1
  episodes: 10
