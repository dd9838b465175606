# PETS as published (Chua et al. 2018; facebookresearch/mbrl-lib conf/algorithm/pets.yaml,
# action_optimizer/cem.yaml, overrides/pets_cartpole.yaml; BASELINES.md): one 200-step trial of
# random actions, the model refitted every 50 env steps (25 epochs, no hold-out, Adam 7.5e-4,
# weight decay 3e-5, batch 256), CEM with 5 iterations, population 350, elite ratio 0.1, α 0.1,
# horizon 15, 20 particles per sequence, a random elite per particle and step (mbrl-lib's
# random_model propagation). Model: 7 members, 5 elites, 4 × 200 SiLU.
schedule:
  warmup_steps: 200
  train_every: 50
planner:
  horizon: 15
  population: 350
  elite_ratio: 0.1
  iterations: 5
  alpha: 0.1
  particles: 20
model:
  members: 7
  elites: 5
  hidden: 200
  layers: 4
  propagation: ts1
model_train:
  lr: 0.00075
  weight_decay: 0.00003
  batch_size: 256
  holdout_ratio: 0.0
  max_epochs: 25
  patience: 25
eval:
  every: 4
  episodes: 5
