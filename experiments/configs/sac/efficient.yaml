# SAC's default preset: the networks, learning rate, gradient clip and collection schedule of CDM's
# `efficient` preset (one update per env step after 1,000 random warm-up steps, an evaluation every
# 250 env steps), on real data only, so that the two are compared at the same settings.
schedule:
  warmup_steps: 1000
  iteration_steps: 250
  updates_per_step: 1
  policy_updates: 0
eval:
  every: 1
  episodes: 10
sac:
  lr: 0.001
  grad_clip: 1.0
