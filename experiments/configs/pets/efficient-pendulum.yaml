# Pendulum: 200-step episodes without termination; an evaluation (3 episodes, 600 planned actions)
# every 1,000 env steps instead of 500 keeps a 5,000-step run near 15 minutes on one core.
eval:
  every: 20
