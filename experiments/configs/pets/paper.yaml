# PETS as published (Chua et al. 2018), following mbrl-lib throughout (facebookresearch/mbrl-lib
# mbrl/examples/conf/algorithm/pets.yaml, action_optimizer/cem.yaml, dynamics_model/
# gaussian_mlp_ensemble.yaml, overrides/pets_cartpole.yaml): one 200-step trial of random actions
# (trial_length 200), the model refitted every 50 env steps (freq_train_model 50; 25 epochs with
# patience 25, no hold-out: validation_ratio 0; Adam 7.5e-4, weight decay 3e-5, batch 256), CEM
# re-planned every step (replan_freq 1) with 5 iterations, population 350, elite ratio 0.1, α 0.1,
# horizon 15, 20 particles per sequence (num_particles), a random elite per particle and step
# (propagation_method random_model). Model: 7 members (ensemble_size), 5 elites, 4 × 200 SiLU,
# log-variance bounds not learned (learn_logvar_bounds: false, "so far this works better").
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
  learn_logvar_bounds: false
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
