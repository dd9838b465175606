algo: "pets"
steps: 5000
seed: 2
device: "auto"
threads: 1
env:
  name: "walker2d"
  max_episode_steps: 0
  reset_noise: 1
  version: 4
  cost: false
  cost_threshold: 0
eval:
  every: 5
  episodes: 1
  checkpoint_every: 1
schedule:
  warmup_steps: 1000
  train_every: 1000
  replay_capacity: 1000000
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
  propagation: "ts1"
  logvar_bound_penalty: 0.01
  noise: 0
  learn_logvar_bounds: true
model_train:
  lr: 0.00075
  weight_decay: 3e-05
  batch_size: 256
  holdout_ratio: 0
  max_holdout: 5000
  patience: 25
  improvement: 0.01
  max_epochs: 25
  bootstrap: true
