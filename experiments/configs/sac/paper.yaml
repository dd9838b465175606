# SAC as published (Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and Applications", Table 1,
# with target entropy −dim(u); the same values in the authors' softlearning variants as carried by
# jannerm/mbpo examples/development/variants.py: hidden_layer_sizes (256, 256), lr 3e-4,
# target_update_interval 1, tau 5e-3, target_entropy 'auto', n_initial_exploration_steps 5000,
# batch_size 256; SB3 and CleanRL use the same network, rates and batch): one update per env step,
# a 1M replay buffer, no gradient clipping, the temperature starting at α = 1 (log α = 0).
# An evaluation of 10 episodes every 2,000 env steps (10 episodes of the 200-step tasks; the MuJoCo
# tasks and Reacher have their own files). The CDM paper's own schedule for SAC is `--preset
# cdm_schedule`.
schedule:
  warmup_steps: 5000
  iteration_steps: 2000
  updates_per_step: 1
  policy_updates: 0
  replay_capacity: 1000000
eval:
  every: 1
  episodes: 10
sac:
  hidden_width: 256
  hidden_layers: 2
  lr: 0.0003
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  init_alpha: 1.0
  learn_alpha: true
  target_entropy_auto: true
  grad_clip: 0.0
