# Pendulum: 200-step episodes without termination; an evaluation (3 episodes, 600 planned actions)
# every 1,000 env steps instead of 500. A 5,000-step run took 2,443 s with another run on the second
# core (≈ 150 ms per planned action); seed 0 evaluated −217.9, −583.2, −127.8, −132.2, −165.9.
eval:
  every: 20
