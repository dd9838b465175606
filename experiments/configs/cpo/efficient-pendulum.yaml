# Pendulum with its |θ̇| > 4 rad/s constraint: a budget of 8 costly steps per episode, below the ≈ 10
# of PPO's unconstrained swing-up (docs/results.md), with the shorter discount of rl-baselines3-zoo's tuned
# Pendulum PPO (γ 0.9, for the reward and the cost) and a trust region of KL ≤ 0.02. Measured
# (docs/results.md): within the budget, but no swing-up within 200,000 env steps.
cpo:
  cost_limit: 8
  gamma: 0.9
  cost_gamma: 0.9
  max_kl: 0.02
