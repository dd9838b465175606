# SAC under the CDM paper's own training schedule (the paper, Appendix C.2), not SAC as published:
# 5,000 random warm-up steps, 10 episodes per iteration, 50 policy updates per iteration, batch 256,
# learning rate 1e-3, gradient-norm clip 1.0, buffer 1M. That is 50 updates per 2,000 env steps on
# the 200-step tasks and per 10,000 on MuJoCo (the env files), 40–200 times fewer updates than
# published SAC makes (`--preset paper`, one per env step). iteration_steps is 10 episodes of the
# 200-step tasks; the 1000-step MuJoCo tasks and Reacher have their own files.
schedule:
  warmup_steps: 5000
  iteration_steps: 2000
  updates_per_step: 0
  policy_updates: 50
  replay_capacity: 1000000
eval:
  every: 1
  episodes: 10
sac:
  lr: 0.001
  batch_size: 256
  grad_clip: 1.0
