algo: pets
schedule:
  warmup_steps: 200
  train_every: 50
planner:
  horizon: 15
  population: 100
  elite_ratio: 0.1
  iterations: 5
  alpha: 0.1
  particles: 5
model:
  members: 7
  elites: 5
  hidden: 200
  layers: 3
model_train:
  max_epochs: 25
  patience: 25
eval:
  every: 10
  episodes: 3
