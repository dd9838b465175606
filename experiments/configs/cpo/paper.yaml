# CPO as OmniSafe configures it (PKU-Alignment/omnisafe omnisafe/configs/on-policy/CPO.yaml,
# `defaults`): one environment (vector_env_nums 1), 20,000 env steps per update (steps_per_epoch),
# observations normalised, rewards and costs not (obs_normalize True, reward_normalize False,
# cost_normalize False), KL ≤ 0.01 (target_kl), 15 conjugate-gradient iterations with damping 0.1
# (cg_iters, cg_damping), γ = γ_C = 0.99, λ = λ_C = 0.95, a budget of 25 per episode (cost_limit),
# 2 × 64 tanh actor and critics, the actor's log-std starting at 0, critics fitted by Adam 1e-3 in
# 10 passes (update_iters) of minibatches of 128 rows (batch_size: 20,000 / 128 = 156 per pass);
# and the line search of omnisafe/algorithms/on_policy/second_order/cpo.py (up to 20 steps,
# `total_steps=20`, shrinking by 0.8). Departures: J_C is the mean cost of the episodes the rollout
# finished (jachiam/cpo's batch; OmniSafe averages its last 100, logger_cfgs.window_lens); the cost
# advantages are centred, not standardised (jachiam/cpo center_safety_vals), so that the
# linearised cost stays in cost units; the critics have no gradient-norm clip (max_grad_norm 40)
# and no L2 term (critic_norm_coef 0.001). OmniSafe's 1e6-step benchmark uses 2,048 steps per
# update (benchmarks/on-policy/README.md): `--set schedule.rollout_steps=2048`.
env:
  cost: true
schedule:
  rollout_steps: 20000
  num_envs: 1
  normalize_obs: true
  normalize_reward: false
cpo:
  hidden_width: 64
  hidden_layers: 2
  gamma: 0.99
  gae_lambda: 0.95
  cost_gamma: 0.99
  cost_lambda: 0.95
  cost_limit: 25
  max_kl: 0.01
  cg_iters: 15
  cg_damping: 0.1
  backtrack_iters: 20
  backtrack_coef: 0.8
  value_lr: 0.001
  value_epochs: 10
  value_minibatches: 156
  init_log_std: 0.0
eval:
  every: 1
  episodes: 10
