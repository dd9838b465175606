# The default preset: PETS's loop (a 200-step random trial, refits every 50 env steps, CEM re-planned
# at every step through a probabilistic ensemble with particles) sized for a two-core CPU; the
# model's log-variance bounds fixed as in mbrl-lib (dynamics_model/gaussian_mlp_ensemble.yaml:
# learn_logvar_bounds: false), whose PETS the `paper` preset follows.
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
  learn_logvar_bounds: false
model_train:
  max_epochs: 25
  patience: 25
eval:
  every: 10
  episodes: 3
