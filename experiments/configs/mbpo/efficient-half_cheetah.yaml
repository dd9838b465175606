# HalfCheetah (1,000-step episodes, 17-dimensional observations): the published 5,000 random steps
# and SAC's target entropy −3 of jannerm/mbpo (examples/config/halfcheetah/0.py: target_entropy -3);
# the model retrained every 1,000 env steps with fits capped at 5 epochs (a fit on 40,000
# transitions costs ≈ 16 s per 5 epochs on one core), 40,000 rollouts per training (the same 40 per
# env step as on Pendulum), 3 SAC updates per env step.
schedule:
  warmup_steps: 5000
  iteration_steps: 1000
  updates_per_step: 3
  rollout_batch: 40000
model_train:
  max_epochs: 5
sac:
  target_entropy_auto: false
  target_entropy: -3
eval:
  every: 1
  episodes: 5
