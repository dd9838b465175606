# HalfCheetah (mbrl-lib overrides/pets_halfcheetah.yaml): 1,000-step trials, the model refitted every
# 1,000 steps (lr 2e-4, weight decay 3e-5, batch 32), horizon 30 (BASELINES.md: population 400,
# elite ratio 0.16, α 0.12 in the PETS paper's settings; mbrl-lib keeps 350 / 0.1 / 0.1).
schedule:
  warmup_steps: 1000
  train_every: 1000
planner:
  horizon: 30
model_train:
  lr: 0.0002
  batch_size: 32
eval:
  every: 1
  episodes: 1
